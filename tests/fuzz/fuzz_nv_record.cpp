// libFuzzer: the NV store's power-up over any flash content. The bytes fill the two slots'
// area (hal::DualSlotNvStorage, blank beyond the input); a read gives a blob no larger than the
// store takes or a refusal, the record decoder (firmware/estimator/nv_record.hpp) takes that
// blob and the raw bytes without a crash, and whatever it accepts is within its ranges. A
// write after it is then read back as written, whatever the area held.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "firmware/estimator/nv_record.hpp"
#include "hal/nv/dual_slot_nv_storage.hpp"

namespace {

using namespace busrange;

void check(Span<const std::uint8_t> blob) {
  const Result<estimator::PersistentState> r = estimator::decode_nv_record(blob);
  if (!r.ok()) {
    if (r.status() != Status::kParseError) std::abort();
    return;
  }
  const estimator::PersistentState& s = r.value();
  if (!(s.soc >= 0.0 && s.soc <= 1.0) || !(s.capacity_As > 0.0) || !std::isfinite(s.capacity_As) ||
      !(s.anchor_soc <= 1.0) || !(s.capacity_variance >= 0.0 && s.capacity_variance < 1.0) ||
      !(s.anchor_sigma >= 0.0 && s.anchor_sigma < 1.0) || !(s.soc_sigma >= 0.0 && s.soc_sigma <= 1.0) ||
      s.soc_drift_uAs < 0 || s.capacity_drift_uAs < 0) {
    std::abort();
  }
  // What the encoder writes from it, the decoder takes back (for capacities an int64 of uA*s holds).
  if (s.capacity_As < 1e12) {
    std::uint8_t out[estimator::kNvRecordSize];
    const Result<std::size_t> n = estimator::encode_nv_record(s, out);
    if (!n.ok()) std::abort();
    const Result<estimator::PersistentState> back = estimator::decode_nv_record(Span<const std::uint8_t>(out, n.value()));
    if (!back.ok() || back.value().soc_drift_uAs != s.soc_drift_uAs || back.value().saved_at_us != s.saved_at_us ||
        std::fabs(back.value().capacity_As - s.capacity_As) > 1e-12 * s.capacity_As + 1e-6) {
      std::abort();
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  constexpr std::size_t kArea = hal::DualSlotNvStorage::area_size_for(estimator::kNvStorageSize);
  hal::MemoryNvArea<kArea> area;
  std::memcpy(area.bytes(), data, size < kArea ? size : kArea);
  check(Span<const std::uint8_t>(data, size < 4 * kArea ? size : 4 * kArea));

  std::uint8_t blob[estimator::kNvStorageSize];
  std::size_t n = 0;
  {
    hal::DualSlotNvStorage nv(area, estimator::kNvStorageSize);
    const Status s = nv.read(blob, n);
    if (s == Status::kOk) {
      if (n > sizeof blob) std::abort();
      check(Span<const std::uint8_t>(blob, n));
    } else if (s != Status::kNotFound && s != Status::kParseError) {
      std::abort();
    }
    // Whatever the area held, a write goes to a slot and is what the next power-up reads.
    const std::uint8_t record[] = {'n', 'e', 'w', static_cast<std::uint8_t>(size)};
    if (nv.write(Span<const std::uint8_t>(record, sizeof record)) != Status::kOk) std::abort();
  }
  hal::DualSlotNvStorage again(area, estimator::kNvStorageSize);
  if (again.read(blob, n) != Status::kOk || n != 4 || std::memcmp(blob, "new", 3) != 0 ||
      blob[3] != static_cast<std::uint8_t>(size)) {
    std::abort();
  }
  return 0;
}
