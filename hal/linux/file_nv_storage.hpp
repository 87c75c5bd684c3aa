// FileNvStorage: the NvStorage blob in a file. A write goes to "<path>.tmp", is synced
// and renamed over the file, so a crash leaves the old or the new blob, never half of
// one. Host-only.
#pragma once

#include <string>

#include "hal/nv_storage.hpp"

namespace busrange::hal {

class FileNvStorage final : public NvStorage {
 public:
  // `capacity`: the largest blob accepted, like an ECU's flash sector.
  FileNvStorage(std::string path, std::size_t capacity) : path_(std::move(path)), capacity_(capacity) {}
  const std::string& error() const { return error_; }  // why the last kIoError

 private:
  Status do_read(Span<std::uint8_t> buffer, std::size_t& length) override;
  Status do_write(Span<const std::uint8_t> blob) override;

  std::string path_;
  std::size_t capacity_;
  std::string error_;
};

}  // namespace busrange::hal
