// NvStorage: one small blob that survives power cycles (the firmware keeps its SoC and
// counters there). Heap-free: builds for the ECU. Backends: MemoryNvStorage (here, for
// tests), DualSlotNvStorage (hal/nv: two alternating slots on an NvArea, power-fail safe;
// busrange-ecu --nv puts it on a FileNvArea).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "firmware/common/span.hpp"
#include "firmware/common/status.hpp"

namespace busrange::hal {

class NvStorage {
 public:

  // Reads the stored blob into `buffer`; its size goes to `length`.
  // Returns: kOk; kNotFound (nothing stored yet); kParseError (something was stored and none
  // of it is readable, DualSlotNvStorage); kBufferTooSmall (blob larger than `buffer`, nothing
  // copied); kIoError.
  Status read(Span<std::uint8_t> buffer, std::size_t& length) { return do_read(buffer, length); }

  // Replaces the stored blob; after a power loss either the old or the replacement is found.
  // Returns: kOk; kBufferTooSmall (larger than the storage holds); kIoError.
  Status write(Span<const std::uint8_t> blob) { return do_write(blob); }

 private:
  virtual Status do_read(Span<std::uint8_t> buffer, std::size_t& length) = 0;
  virtual Status do_write(Span<const std::uint8_t> blob) = 0;

 protected:
  // Never deleted through the interface: no virtual destructor, so no deleting destructor that
  // names operator delete (the ECU links none). A backend's own destructor is public.
  ~NvStorage() = default;
};

template <std::size_t kCapacity>
class MemoryNvStorage final : public NvStorage {
 private:
  Status do_read(Span<std::uint8_t> buffer, std::size_t& length) override {
    if (!stored_) return Status::kNotFound;
    if (buffer.size() < size_) return Status::kBufferTooSmall;
    if (size_ > 0) std::memcpy(buffer.data(), bytes_, size_);
    length = size_;
    return Status::kOk;
  }
  Status do_write(Span<const std::uint8_t> blob) override {
    if (blob.size() > kCapacity) return Status::kBufferTooSmall;
    if (!blob.empty()) std::memcpy(bytes_, blob.data(), blob.size());
    size_ = blob.size();
    stored_ = true;
    return Status::kOk;
  }

  std::uint8_t bytes_[kCapacity] = {};
  std::size_t size_ = 0;
  bool stored_ = false;
};

}  // namespace busrange::hal
