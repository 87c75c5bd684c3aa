// UnkeptNvArea: the NV area of the emulation images (firmware/target/*_main.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "firmware/estimator/nv_record.hpp"
#include "hal/nv/dual_slot_nv_storage.hpp"

namespace busrange::target {

// The NV store: the power-fail-safe DualSlotNvStorage, as on a real ECU, over an area that stands
// for its data flash: it reads as erased and keeps nothing it is given (the image has no flash
// driver, and a RAM copy would cost 280 B of the 16 KiB that a real ECU keeps in flash). So every
// run is a first start (busrange-ecu without --nv), and key-off saves run the slots' code on the
// target: the heap trap and the no-double check cover it.
class UnkeptNvArea final : public hal::NvArea {
 public:
  std::size_t size() const override {
    return hal::DualSlotNvStorage::area_size_for(estimator::kNvRecordSize);
  }

 private:
  Status do_read(std::size_t, Span<std::uint8_t> out) override {
    if (!out.empty()) std::memset(out.data(), hal::kNvErased, out.size());
    return Status::kOk;
  }
  Status do_erase(std::size_t, std::size_t) override { return Status::kOk; }
  Status do_write(std::size_t, Span<const std::uint8_t>) override { return Status::kOk; }
};

}  // namespace busrange::target
