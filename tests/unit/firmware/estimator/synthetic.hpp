// Synthetic inputs for the estimator tests: a bus state held by the test and sent as
// signal samples at their DBC cycle times (fresh every cycle, like frames).
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>

#include "firmware/estimator/estimator.hpp"
#include "firmware/estimator/units.hpp"
#include "firmware/vehicle/vehicle_params.hpp"

namespace busrange::estimator::test {

inline constexpr double kDt = 0.01;

// Pack terminal voltage at rest for a true SoC (the OCV table, pack level).
inline double pack_ocv(double soc) { return kXcelsiorCharge40.pack_ocv_V(soc); }

struct BusState {
  std::array<double, kSignalCount> value{};
  std::array<bool, kSignalCount> present{};  // false: the signal's frames stop
  BusState() {
    present.fill(true);
    value[index(Signal::kBatteryVoltage)] = pack_ocv(0.8);
    value[index(Signal::kBatteryTemperature)] = 25.0;
    value[index(Signal::kRouteDistanceToGo)] = 0.0;
  }
  double& operator[](Signal s) { return value[index(s)]; }
};

// Drives an estimator tick by tick, each signal fresh at its own cycle time.
template <typename T>
class Driver {
 public:
  explicit Driver(const EstimatorConfig& c = {}, double dt = kDt) : config_(c), dt_(dt) {}

  EstimatorInputs<T> inputs(const BusState& bus) {
    EstimatorInputs<T> in;
    for (std::size_t i = 0; i < kSignalCount; ++i) {
      const auto period = std::max<std::int64_t>(1, static_cast<std::int64_t>(config_.faults.signals[i].cycle_s / dt_ + 0.5));
      // In T's unit of the signal (SI for a float; hA, daV, 1,024 m for Fixed: units.hpp).
      in.signals[i].value = numerics::from_double<T>(bus.value[i] / signal_unit<T>(static_cast<Signal>(i)));
      in.signals[i].fresh = bus.present[i] && tick_ % period == 0;
      in.signals[i].valid = true;
    }
    ++tick_;
    return in;
  }
  // Runs `seconds` of ticks; returns the last outputs.
  template <typename E>
  EstimatorOutputs<T> run(E& est, const BusState& bus, double seconds) {
    const auto n = static_cast<std::int64_t>(seconds / dt_ + 0.5);
    EstimatorOutputs<T> out{};
    const auto dt_us = static_cast<std::int32_t>(dt_ * 1e6 + 0.5);  // Fixed counts with these
    for (std::int64_t k = 0; k < n; ++k) out = est.step(inputs(bus), numerics::from_double<T>(dt_), dt_us);
    return out;
  }

 private:
  EstimatorConfig config_;
  double dt_;
  std::int64_t tick_ = 0;
};

// A stored record for a given SoC (capacity nominal, no anchor).
inline std::array<std::uint8_t, kNvRecordSize> record_for(double soc, double capacity_As = kXcelsiorCharge40.capacity_As()) {
  std::array<std::uint8_t, kNvRecordSize> buf{};
  PersistentState s;
  s.soc = soc;
  s.capacity_As = capacity_As;
  // A buffer of kNvRecordSize always holds the record: the result cannot be an error.
  static_cast<void>(encode_nv_record(s, buf));
  return buf;
}

}  // namespace busrange::estimator::test
