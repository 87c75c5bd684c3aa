// libFuzzer: the firmware's 10 ms task over arbitrary candump text, as busrange-ecu --replay runs
// it (hal::ReplayCanBus in virtual time, its gap and time-back rules, app::EcuApp with the
// built-in bus). No crash, no hang (the ticks are bounded by the log's gaps), and the outputs'
// invariants hold every tick: the estimator's outputs finite (SoC within 0..1, the range band
// ordered), and every frame sent decodes through the DBC with each signal valid and within its
// range, or marked NotAvailable / Error, never out of range.
#include <sys/mman.h>
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "dbc/busrange_dbc_bus.hpp"
#include "firmware/app/ecu_app.hpp"
#include "hal/nv_storage.hpp"
#include "hal/replay/replay_can_bus.hpp"

namespace {

using namespace busrange;

struct CheckSent {
  template <typename M, typename V>
  void operator()(const M&, const V& validity) {
    static_assert(sizeof(V) == M::kSignalCount * sizeof(dbc::Validity), "one Validity per signal");
    const auto* v = reinterpret_cast<const dbc::Validity*>(&validity);
    for (std::size_t i = 0; i < M::kSignalCount; ++i) {
      if (v[i] != dbc::Validity::kValid && v[i] != dbc::Validity::kNotAvailable && v[i] != dbc::Validity::kError) {
        std::fprintf(stderr, "%s: signal %zu is %s\n", M::kName, i, dbc::to_string(v[i]));
        std::abort();
      }
    }
  }
};

// The replay for the app to receive from; what the app sends is checked, not written.
class CheckingBus final : public hal::CanBus {
 public:
  explicit CheckingBus(hal::ReplayCanBus& in) : in_(in) {}

 private:
  Status do_send(const hal::CanFrame& f) override {
    CheckSent check;
    const Status s = dbc::bus::dispatch(f.id, f.extended, f.data.data(), f.length, check);
    if (s != Status::kOk) {
      std::fprintf(stderr, "sent frame %X (length %u) does not decode: %s\n", static_cast<unsigned>(f.id),
                   static_cast<unsigned>(f.length), to_string(s));
      std::abort();
    }
    return Status::kOk;
  }
  Status do_receive(hal::CanFrame& f, std::uint32_t timeout_us) override { return in_.receive(f, timeout_us); }
  Status do_set_filters(Span<const hal::CanFilter> filters) override { return in_.set_filters(filters); }
  hal::ReplayCanBus& in_;
};

void check_outputs(const app::AppEstimator& est) {
  const auto& o = est.outputs();
  const float values[] = {o.soc, o.soc_model, o.capacity_Ah, o.soh, o.soc_uncertainty, o.battery_current_A,
                          o.model_current_A, o.battery_voltage_V, o.consumed_kWh, o.regenerated_kWh, o.distance_km,
                          o.trip_kWh_per_km, o.window_kWh_per_km, o.usable_kWh, o.range_km, o.range_low_km,
                          o.range_high_km};
  for (float v : values) {
    if (!std::isfinite(v)) std::abort();
  }
  if (!(o.soc >= 0.0f && o.soc <= 1.0f)) std::abort();
  if (!(o.range_low_km <= o.range_km && o.range_km <= o.range_high_km)) std::abort();
}

int log_fd() {
  static const int fd = memfd_create("fuzz_replay.log", 0);
  if (fd < 0) std::abort();
  return fd;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const int fd = log_fd();
  if (ftruncate(fd, 0) != 0 || pwrite(fd, data, size, 0) != static_cast<ssize_t>(size)) std::abort();
  const std::string path = "/proc/self/fd/" + std::to_string(fd);

  hal::ReplayCanBus replay;
  hal::ReplayOptions options;
  options.max_gap_us = app::kMaxTickGap_us;
  options.max_reorder_us = hal::ReplayOptions::kDefaultMaxReorder_us;
  replay.reader().set_diagnostics([](const std::string&) {});  // malformed lines: counted, not printed
  if (replay.open(path, options) != Status::kOk) return 0;
  CheckingBus bus(replay);
  hal::MemoryNvStorage<estimator::kNvStorageSize> nv;
  app::EcuApp ecu(kXcelsiorCharge40, bus, nv);
  std::int64_t t = replay.clock().now_us();
  static_cast<void>(ecu.power_up(t));  // kNotFound: a first start
  // At most 30 s of log time an input (a gap over 60 s is jumped: at most 6,000 ticks a frame
  // anyway): more inputs a second for the bounded CI run.
  for (int ticks = 0; ticks < 3000; ++ticks) {
    replay.advance_to(t);
    if (ecu.tick(t) == Status::kEndOfStream) break;
    check_outputs(ecu.estimator());
    t = replay.next_tick_us(t + app::kTickPeriod_us);
  }
  return 0;
}
