// FileNvArea under DualSlotNvStorage, as busrange-ecu --nv uses them: a missing file is
// blank, records alternate in one file written in place (same inode), a new process reads the
// newest, a spoilt slot gives the other one.
#include "hal/linux/file_nv_area.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "hal/nv/dual_slot_nv_storage.hpp"

namespace busrange::hal {
namespace {

std::string temp_path(const char* name) {
  return testing::TempDir() + "/busrange_" + std::to_string(::getpid()) + "_" + name;
}

std::vector<std::uint8_t> blob(std::uint8_t tag) { return std::vector<std::uint8_t>(124, tag); }

Status read(const std::string& path, std::vector<std::uint8_t>& out) {
  FileNvArea area(path, 2 * kFileNvSlotStride);
  DualSlotNvStorage nv(area, 256);
  std::array<std::uint8_t, 256> buf{};
  std::size_t n = 0;
  const Status s = nv.read(buf, n);
  out.assign(buf.begin(), buf.begin() + (s == Status::kOk ? n : 0));
  return s;
}

Status write(const std::string& path, const std::vector<std::uint8_t>& b) {
  FileNvArea area(path, 2 * kFileNvSlotStride);
  DualSlotNvStorage nv(area, 256);
  return nv.write(Span<const std::uint8_t>(b.data(), b.size()));
}

TEST(FileNvArea, AlternatingSlotsInOneFileWrittenInPlace) {
  const std::string path = temp_path("nv.bin");
  std::remove(path.c_str());
  std::vector<std::uint8_t> got;
  EXPECT_EQ(read(path, got), Status::kNotFound);
  ASSERT_EQ(write(path, blob(1)), Status::kOk);
  struct stat first {};
  ASSERT_EQ(::stat(path.c_str(), &first), 0);
  ASSERT_EQ(write(path, blob(2)), Status::kOk);
  ASSERT_EQ(write(path, blob(3)), Status::kOk);
  struct stat after {};
  ASSERT_EQ(::stat(path.c_str(), &after), 0);
  EXPECT_EQ(first.st_ino, after.st_ino);  // no temporary file renamed over it
  // slot B erased to max_blob (256) before its blob
  EXPECT_EQ(after.st_size, static_cast<off_t>(kFileNvSlotStride + kNvSlotHeaderSize + 256));
  ASSERT_EQ(read(path, got), Status::kOk);
  EXPECT_EQ(got, blob(3));  // slot A (1, then 3); B holds 2
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(kNvSlotHeaderSize + 10);
    f.put('\x77');  // spoil A's blob
  }
  ASSERT_EQ(read(path, got), Status::kOk);
  EXPECT_EQ(got, blob(2));
  std::remove(path.c_str());
}

TEST(FileNvArea, ErrorsAreIoErrors) {
  const std::string dir = testing::TempDir();
  FileNvArea area(dir, 2 * kFileNvSlotStride);  // a folder
  std::array<std::uint8_t, 4> buf{};
  EXPECT_EQ(area.read(0, buf), Status::kIoError);
  EXPECT_NE(area.error().find("not a regular file"), std::string::npos) << area.error();
  FileNvArea missing_dir("/nonexistent-dir/nv.bin", 2 * kFileNvSlotStride);
  EXPECT_EQ(missing_dir.write(0, Span<const std::uint8_t>(buf.data(), buf.size())), Status::kIoError);
  EXPECT_EQ(area.read(2 * kFileNvSlotStride - 1, buf), Status::kInvalidArgument);
}

}  // namespace
}  // namespace busrange::hal
