// FileNvArea: an NvArea in a file, written in place (pwrite, then fsync), like a flash
// region: no temporary file and no rename, so the file's name and inode stay. Bytes beyond the
// file's end read as erased (a missing file is a blank area; the first write creates it).
// Host-only. With DualSlotNvStorage, give it 2 x kFileNvSlotStride: each slot then has its own
// 4 KiB page, so a page torn by the file system or the disk holds one slot, never both.
#pragma once

#include <string>

#include "hal/nv_area.hpp"

namespace busrange::hal {

inline constexpr std::size_t kFileNvSlotStride = 4096;

class FileNvArea final : public NvArea {
 public:
  FileNvArea(std::string path, std::size_t size) : path_(std::move(path)), size_(size) {}
  std::size_t size() const override { return size_; }
  const std::string& error() const { return error_; }  // why the last kIoError

 private:
  Status do_read(std::size_t offset, Span<std::uint8_t> out) override;
  Status do_erase(std::size_t offset, std::size_t count) override;
  Status do_write(std::size_t offset, Span<const std::uint8_t> bytes) override;
  Status put(std::size_t offset, const std::uint8_t* data, std::size_t count, bool sync);

  std::string path_;
  std::size_t size_;
  std::string error_;
};

}  // namespace busrange::hal
