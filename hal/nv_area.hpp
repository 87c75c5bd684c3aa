// NvArea: a small byte-addressed non-volatile region, as an ECU's data flash or EEPROM is
// (two sectors for the DualSlotNvStorage that sits on it). Heap-free: builds for the ECU.
// Backends: MemoryNvArea (here: RAM, for tests and the emulated ECU), FileNvArea (hal/linux).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "firmware/common/span.hpp"
#include "firmware/common/status.hpp"

namespace busrange::hal {

inline constexpr std::uint8_t kNvErased = 0xFF;  // what an erased byte reads as (NOR flash)

class NvArea {
 public:

  virtual std::size_t size() const = 0;

  // Copies `out.size()` bytes from `offset`. Returns: kOk; kInvalidArgument (beyond size());
  // kIoError.
  Status read(std::size_t offset, Span<std::uint8_t> out) {
    if (offset > size() || out.size() > size() - offset) return Status::kInvalidArgument;
    return do_read(offset, out);
  }
  // Sets `count` bytes from `offset` to kNvErased (flash: erases the sectors they are in, so
  // the caller erases only whole slots). A power loss during it leaves any content there.
  // Returns: kOk; kInvalidArgument; kIoError.
  Status erase(std::size_t offset, std::size_t count) {
    if (offset > size() || count > size() - offset) return Status::kInvalidArgument;
    return do_erase(offset, count);
  }
  // Programs `bytes` at `offset` (erased before) and makes them durable before returning. A
  // power loss during it leaves the bytes before the cut written, the one at the cut anything
  // and the rest as they were. Returns: kOk; kInvalidArgument; kIoError.
  Status write(std::size_t offset, Span<const std::uint8_t> bytes) {
    if (offset > size() || bytes.size() > size() - offset) return Status::kInvalidArgument;
    return do_write(offset, bytes);
  }

 private:
  virtual Status do_read(std::size_t offset, Span<std::uint8_t> out) = 0;
  virtual Status do_erase(std::size_t offset, std::size_t count) = 0;
  virtual Status do_write(std::size_t offset, Span<const std::uint8_t> bytes) = 0;

 protected:
  // Never deleted through the interface: no virtual destructor, so no deleting destructor that
  // names operator delete (the ECU links none). A backend's own destructor is public.
  ~NvArea() = default;
};

// An area in RAM, erased at construction. `bytes()` is the raw content (tests tear and
// inspect it; a power cycle is another DualSlotNvStorage over the same area).
template <std::size_t kSize>
class MemoryNvArea final : public NvArea {
 public:
  MemoryNvArea() { std::memset(bytes_, kNvErased, kSize); }
  std::size_t size() const override { return kSize; }
  std::uint8_t* bytes() { return bytes_; }

 private:
  Status do_read(std::size_t offset, Span<std::uint8_t> out) override {
    if (!out.empty()) std::memcpy(out.data(), bytes_ + offset, out.size());
    return Status::kOk;
  }
  Status do_erase(std::size_t offset, std::size_t count) override {
    std::memset(bytes_ + offset, kNvErased, count);
    return Status::kOk;
  }
  Status do_write(std::size_t offset, Span<const std::uint8_t> bytes) override {
    if (!bytes.empty()) std::memcpy(bytes_ + offset, bytes.data(), bytes.size());
    return Status::kOk;
  }

  std::uint8_t bytes_[kSize];
};

}  // namespace busrange::hal
