// RegenBlock: the regen block the firmware runs, chosen at run time (thesis Figure 11).
//
//  - PBM: the analytical model's efficiency-vs-SoC table (RegenEfficiencyTable, eq. 11).
//  - PIML: a trained network (firmware/nn) that maps the regen operating point to P_EM.
//
// The network is held by reference (it lives in static storage: a generated header's
// arrays on the ECU, a loaded weights file on the host) behind one function pointer,
// so the block has one type whatever the network's size or kernel, needs no heap and
// no virtual functions. The input order is fixed in one place: regen_features().
//
// The network applies only in regen, and its output is held to the physical envelope:
// P_EM in [T omega, 0] (never the wrong sign, never more than the mechanical power).
// A non-finite output falls back to the table for that call. Both are counted
// (envelope_clamps(), non_finite()) so that the estimator can report them.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <utility>

#include "firmware/model/regen.hpp"
#include "firmware/nn/regen_shapes.hpp"
#include "firmware/numerics/scalar.hpp"
#include "firmware/vehicle/vehicle_params.hpp"

namespace busrange::model {

// theta = [T_diff, omega_diff, eta_EM] (+ SoC, + battery temperature) in the order of
// nn::RegenInput. T_diff is the motor torque: the machine drives the differential.
template <typename T, std::size_t N>
constexpr std::array<T, N> regen_features(const RegenInputs<T>& in) {
  static_assert(N >= 3 && N <= 5, "the regen network takes 3, 4 or 5 inputs");
  std::array<T, N> x{};
  x[nn::kRegenTorque] = in.motor_torque_Nm;
  x[nn::kRegenSpeed] = in.motor_speed_rad_s;
  x[nn::kRegenMachineEfficiency] = in.willans_efficiency;
  if constexpr (N > nn::kRegenSoc) x[nn::kRegenSoc] = in.soc;
  if constexpr (N > nn::kRegenBatteryTemperature) x[nn::kRegenBatteryTemperature] = in.battery_temperature_C;
  return x;
}

// A network seen through one call: P_EM (W) for the regen inputs. `Net` is nn::Mlp<U, S>
// or nn::QuantMlp<W, S>; its predict() takes physical inputs. The saturation count of
// the integer kernels goes to `saturations`.
template <typename T>
struct RegenNetworkRef {
  const void* network = nullptr;
  T (*power_W)(const void* network, const RegenInputs<T>& in, std::uint32_t& saturations) = nullptr;

  constexpr bool valid() const { return network != nullptr && power_W != nullptr; }
};

namespace detail {
template <typename Net, typename = void>
struct CountsSaturations : std::false_type {};
template <typename Net>
struct CountsSaturations<Net, std::void_t<decltype(std::declval<const Net&>().predict(
                                  std::declval<const typename Net::Input&>(), std::declval<std::uint32_t&>()))>>
    : std::true_type {};
}  // namespace detail

template <typename T, typename Net>
constexpr RegenNetworkRef<T> regen_network_ref(const Net& net) {
  RegenNetworkRef<T> ref;
  ref.network = &net;
  ref.power_W = [](const void* n, const RegenInputs<T>& in, std::uint32_t& saturations) -> T {
    using Value = typename Net::Input::value_type;
    const auto x_T = regen_features<T, Net::NetShape::kInputs>(in);
    // The features as the network's value type: the same array when the types agree (no copy).
    const auto& x = [&]() -> decltype(auto) {
      if constexpr (std::is_same_v<Value, T>) {
        return (x_T);
      } else {
        typename Net::Input converted;
        for (std::size_t i = 0; i < converted.size(); ++i) converted[i] = static_cast<Value>(x_T[i]);
        return converted;
      }
    }();
    const Net& network = *static_cast<const Net*>(n);
    if constexpr (detail::CountsSaturations<Net>::value) {
      return static_cast<T>(network.predict(x, saturations)[nn::kRegenPowerOutput]);
    } else {
      return static_cast<T>(network.predict(x)[nn::kRegenPowerOutput]);
    }
  };
  return ref;
}

enum class RegenMode : std::uint8_t { kTable, kNetwork };

template <typename T>
class RegenBlock {
 public:
  // PBM: the table alone.
  explicit constexpr RegenBlock(const VehicleParams& p) : table_(p) {}
  // PIML: the network, the table kept for a non-finite output.
  constexpr RegenBlock(const VehicleParams& p, RegenNetworkRef<T> network) : table_(p), network_(network) {}

  RegenMode mode() const { return network_.valid() ? RegenMode::kNetwork : RegenMode::kTable; }

  T electric_power_W(const RegenInputs<T>& in) const {
    if (!network_.valid() || !(in.motor_torque_Nm < T(0))) return table_.electric_power_W(in);
    T p = network_.power_W(network_.network, in, counters_.saturations);
    if (!(p - p == T(0))) {  // NaN or inf (p - p is NaN for both): not trusted
      ++counters_.non_finite;
      return table_.electric_power_W(in);
    }
    const T mech = in.motor_torque_Nm * in.motor_speed_rad_s;  // <= 0 in regen
    if (p > T(0)) {
      p = T(0);
      ++counters_.envelope_clamps;
    } else if (p < mech) {
      p = mech;
      ++counters_.envelope_clamps;
    }
    return p;
  }

  // The efficiency the table gives (the estimator's regen-clip reference uses it).
  T table_efficiency(T soc) const { return table_.efficiency(soc); }

  struct Counters {
    std::uint32_t envelope_clamps = 0;  // network output outside [T omega, 0], held to it
    std::uint32_t non_finite = 0;       // network output NaN or inf, the table used
    std::uint32_t saturations = 0;      // integer kernels' clamps (0 for a float network)
  };
  const Counters& counters() const { return counters_; }

 private:
  RegenEfficiencyTable<T> table_;
  RegenNetworkRef<T> network_{};
  mutable Counters counters_{};  // the model's step is const; the counts are diagnostics
};

// RegenHold: one caller's last regen result, reused while its operating point stands still.
// The estimator runs the model every 10 ms tick, but the regen block's inputs change only with
// a new speed sample (100 ms: speed and acceleration are held between samples), a new battery
// temperature (1 s) or the SoC, which drifts by less than 1e-4 in 100 ms even at the charge
// limit. So the block (the network: most of a regen tick) is evaluated again only when the
// torque, speed, machine efficiency or temperature change, or the SoC has moved more than
// kSocStep from the held result's: once per speed sample, not every tick.
template <typename T>
class RegenHold {
 public:
  static constexpr T kSocStep = numerics::from_double<T>(1e-4);  // 0.01 pp of SoC

  template <typename Regen>
  T electric_power_W(const Regen& block, const RegenInputs<T>& in) {
    if (!(held_ && holds(in))) {
      power_W_ = block.electric_power_W(in);
      key_ = in;
      held_ = true;
      ++evaluations_;
    }
    return power_W_;
  }

  // The block's evaluations so far (the rest of the calls were answered from the hold).
  std::uint32_t evaluations() const { return evaluations_; }

 private:
  bool holds(const RegenInputs<T>& in) const {  // NaN inputs never hold: evaluated each call
    return in.motor_torque_Nm == key_.motor_torque_Nm && in.motor_speed_rad_s == key_.motor_speed_rad_s &&
           in.willans_efficiency == key_.willans_efficiency &&
           in.battery_temperature_C == key_.battery_temperature_C && numerics::abs(in.soc - key_.soc) <= kSocStep;
  }

  RegenInputs<T> key_{};
  T power_W_ = T(0);
  bool held_ = false;
  std::uint32_t evaluations_ = 0;
};

}  // namespace busrange::model
