// A 32-bit hash of a VehicleParams, which the ECU broadcasts so that a log can be
// matched to the parameters it ran with, and the list of fields it is computed over.
//
// Canonical serialisation, hashed with 32-bit FNV-1a (offset basis 2166136261, prime
// 16777619), fields in the order of visit_vehicle_params() (= declaration order):
//   double  -> its IEEE-754 binary64 bit pattern, 8 bytes little-endian
//   int     -> two's complement, 4 bytes little-endian
//   Table1D -> size as 4 bytes little-endian, then x[0..size), then y[0..size) as doubles
//              (breakpoints beyond size do not count)
// So equal parameters hash equal on every platform, and 0.0 and -0.0 differ.
// Header-only, constexpr, no heap: it builds for the ECU too.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/numerics/lookup_table.hpp"
#include "firmware/vehicle/vehicle_params.hpp"

namespace busrange {

// Calls the visitor once per field of `p` (VehicleParams or const VehicleParams), in
// declaration order, with the section of vehicle_params.hpp it belongs to:
//   v(section, name, double&)   v(section, name, int&)
//   v(section, name, Table1D<double, N>&, x_name, y_name)
// The one list of fields shared by the hash and the vehicle files (sim/config).
template <typename Params, typename Visitor>
constexpr void visit_vehicle_params(Params& p, Visitor&& v) {
  v("body", "curb_mass_kg", p.curb_mass_kg);
  v("body", "payload_kg", p.payload_kg);
  v("body", "max_payload_kg", p.max_payload_kg);
  v("body", "rotating_mass_fraction", p.rotating_mass_fraction);
  v("body", "air_density_kg_m3", p.air_density_kg_m3);
  v("body", "drag_coefficient", p.drag_coefficient);
  v("body", "frontal_area_m2", p.frontal_area_m2);
  v("body", "rolling_resistance", p.rolling_resistance);
  v("body", "gravity_m_s2", p.gravity_m_s2);
  v("wheel", "tire_radius_m", p.tire_radius_m);
  v("wheel", "loaded_radius_factor", p.loaded_radius_factor);
  v("wheel", "effective_radius_factor", p.effective_radius_factor);
  v("final_drive", "final_drive_ratio", p.final_drive_ratio);
  v("final_drive", "final_drive_efficiency", p.final_drive_efficiency);
  v("motor", "motor_max_torque_Nm", p.motor_max_torque_Nm);
  v("motor", "motor_max_power_W", p.motor_max_power_W);
  v("motor", "motor_max_speed_rad_s", p.motor_max_speed_rad_s);
  v("motor", "willans_efficiency", p.willans_efficiency);
  v("motor", "willans_loss_torque_Nm", p.willans_loss_torque_Nm);
  v("motor", "regen_efficiency_vs_soc", p.regen_efficiency_vs_soc, "soc", "efficiency");
  v("inverter", "inverter_efficiency", p.inverter_efficiency);
  v("battery", "capacity_Ah", p.capacity_Ah);
  v("battery", "r_discharge_ohm", p.r_discharge_ohm);
  v("battery", "r_charge_ohm", p.r_charge_ohm);
  v("battery", "cells_series", p.cells_series);
  v("battery", "cells_parallel", p.cells_parallel);
  v("battery", "cell_ocv_vs_soc", p.cell_ocv_vs_soc, "soc", "ocv_V");
  v("battery", "max_discharge_current_A", p.max_discharge_current_A);
  v("battery", "max_charge_current_A", p.max_charge_current_A);
  v("battery", "min_cell_voltage_V", p.min_cell_voltage_V);
  v("battery", "max_cell_voltage_V", p.max_cell_voltage_V);
  v("aux", "aux_power_W", p.aux_power_W);
  v("range", "reserve_soc", p.reserve_soc);
}

// A field added to VehicleParams changes its size: add it to visit_vehicle_params()
// above (and a comment to sim/config/vehicle_toml.cpp), then update this number.
static_assert(sizeof(VehicleParams) == 29 * sizeof(double) + 2 * sizeof(int) +
                                           sizeof(numerics::Table1D<double, kRegenTableCapacity>) +
                                           sizeof(numerics::Table1D<double, kOcvTableCapacity>),
              "VehicleParams changed: update visit_vehicle_params()");

namespace detail {

struct Fnv1a32 {
  std::uint32_t value = 2166136261u;

  constexpr void byte(std::uint8_t b) {
    value ^= static_cast<std::uint32_t>(b);
    value *= 16777619u;
  }
  constexpr void u32(std::uint32_t v) {
    for (unsigned i = 0; i < 4; ++i) byte(static_cast<std::uint8_t>(v >> (8u * i)));
  }
  constexpr void f64(double d) {
    // C++17 has no constexpr std::bit_cast; GCC and Clang provide the builtin.
    const auto bits = __builtin_bit_cast(std::uint64_t, d);
    for (unsigned i = 0; i < 8; ++i) byte(static_cast<std::uint8_t>(bits >> (8u * i)));
  }

  constexpr void operator()(const char*, const char*, const double& d) { f64(d); }
  constexpr void operator()(const char*, const char*, const int& n) { u32(static_cast<std::uint32_t>(n)); }
  template <std::size_t N>
  constexpr void operator()(const char*, const char*, const numerics::Table1D<double, N>& t, const char*,
                            const char*) {
    u32(static_cast<std::uint32_t>(t.size));
    const std::size_t size = t.size <= N ? t.size : N;  // a bad size must not read past the arrays
    for (std::size_t i = 0; i < size; ++i) f64(t.x[i]);
    for (std::size_t i = 0; i < size; ++i) f64(t.y[i]);
  }
};

}  // namespace detail

constexpr std::uint32_t param_hash(const VehicleParams& p) {
  detail::Fnv1a32 h;
  visit_vehicle_params(p, h);
  return h.value;
}

}  // namespace busrange
