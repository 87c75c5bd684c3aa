// BusModel: the thesis's physics-based bus model (chapter 2, eq. 1-17), one step.
//
// Backward-facing: speed and acceleration in, the wheel force that motion needs, then
// down the driveline to the battery current and voltage. The step is a pure function
// of its inputs and the SoC; the SoC itself is integrated by the caller with an
// integer Coulomb counter (eq. 18, numerics/coulomb_counter.hpp), so the same model
// serves the simulator, the estimator and the route look-ahead.
//
// Where a request exceeds what the bus can do, the model limits it and says so
// (ModelOutputs::flags):
//  - traction beyond the torque/power envelope or the battery's discharge limit is
//    cut; the outputs then describe the achieved force and acceleration (accel_m_s2),
//    which a forward simulation uses to let the speed lag the cycle;
//  - regen beyond the envelope or the battery's charge limit goes to the friction
//    brakes (the requested deceleration is still met);
//  - at standstill with no traction request the brakes hold the bus: only aux draws.
//
// Sign convention: traction draws positive battery current, regen negative. Every
// power is positive when it flows from the battery towards the road.
//
// Template parameters: the scalar T (double, float; see numerics/scalar.hpp) and the
// regen block: RegenBlock (regen_block.hpp), the efficiency table or a network, chosen at run time.
#pragma once

#include <cstdint>

#include "firmware/model/battery.hpp"
#include "firmware/model/driveline.hpp"
#include "firmware/model/electric_machine.hpp"
#include "firmware/model/model_flags.hpp"
#include "firmware/model/regen_block.hpp"
#include "firmware/model/road_load.hpp"
#include "firmware/numerics/scalar.hpp"
#include "firmware/vehicle/vehicle_params.hpp"

namespace busrange::model {

template <typename T>
struct ModelInputs {
  T speed_m_s = T(0);     // >= 0
  T accel_m_s2 = T(0);    // requested
  T grade = T(0);         // rise/run
  T wind_m_s = T(0);      // along the direction of travel
  T aux_power_W = T(0);   // auxiliaries at the DC link
  T battery_temperature_C = T(25);  // for a regen block that uses it (the network's extended inputs)
  // The BMS's charge current limit now (its BMS_Limits frame), where one is known; < 0: none,
  // the vehicle's datasheet limit alone. Regen beyond it goes to the friction brakes, as on
  // the bus: in the cold or near full charge the BMS takes less than the machine can give.
  T charge_limit_A = T(-1);
};

template <typename T>
struct ModelOutputs {
  // Motion
  T accel_m_s2;               // achieved (= requested unless traction was limited)
  T requested_wheel_force_N;  // what the request needs at the road
  T wheel_force_N;            // achieved F_w (traction + friction brakes)
  T friction_force_N;         // <= 0: the friction brakes' share of F_w
  T wheel_torque_Nm;          // from the motor, at the wheel (eq. 4)
  T wheel_speed_rad_s;        // eq. 6
  T motor_torque_Nm;          // eq. 8
  T motor_speed_rad_s;        // eq. 9
  // Power chain (W), positive towards the road
  T mech_power_W;             // T_m omega_m at the motor shaft
  T em_power_W;               // P_EM, electric side of the machine (eq. 10)
  T inverter_power_W;         // DC side of the motor inverter (eq. 12)
  T inverter_power_unlimited_W;  // the same before the battery's charge limit cut regen
  T aux_power_W;
  T battery_power_W;          // at the terminals
  // Battery (eq. 13-17)
  T battery_current_A;        // I_batt = I_M-Inv + I_aux-Inv
  T motor_current_A;          // I_M-Inv
  T aux_current_A;            // I_aux-Inv
  T battery_voltage_V;
  T ocv_V;
  // Losses (W) for the energy balance; each >= 0 except the wheel-radius term,
  // which follows the sign of the axle power (see driveline.hpp).
  T loss_wheel_radius_W;
  T loss_final_drive_W;
  T loss_machine_W;
  T loss_inverter_W;
  T loss_resistive_W;
  T loss_friction_brake_W;
  // Regen efficiency the block applied (P_EM / P_mech), 0 outside regen
  T regen_efficiency;
  std::uint16_t flags;
};
// BusModel::step does not zero its outputs: a new field must be assigned there.
static_assert(sizeof(ModelOutputs<float>) == 27 * sizeof(float), "a new ModelOutputs field: assign it in BusModel::step");

template <typename T, typename Regen = RegenBlock<T>>
class BusModel {
 public:
  // constexpr: a fixed-point model can be built at compile time (no double in the image).
  explicit constexpr BusModel(const VehicleParams& p) : BusModel(p, Regen(p)) {}
  constexpr BusModel(const VehicleParams& p, const Regen& regen)
      : road_(p),
        driveline_(p),
        machine_(p),
        regen_(regen),
        battery_(p),
        inverter_efficiency_(numerics::from_double<T>(p.inverter_efficiency)),
        inv_inverter_efficiency_(numerics::from_double<T>(1.0 / p.inverter_efficiency)) {}

  // The regen block's inputs for this request, exactly as step() first passes them (before
  // any charge-limit scaling): what `busrange extract` computes for training, so that the
  // network sees at run time what it learnt from. `in_regen` is false where the motor
  // does not brake (traction, standstill); the inputs are then those of no regen.
  RegenInputs<T> regen_inputs(const ModelInputs<T>& in, T soc, bool* in_regen = nullptr) const {
    const OperatingPoint op = operating_point(in, soc);
    if (in_regen != nullptr) *in_regen = op.motor_torque < T(0);
    return regen_inputs_at(op);
  }

  // `hold`: the caller's RegenHold, which answers a regen request whose operating point has
  // not moved since the last (regen_block.hpp); nullptr evaluates the block every step.
  ModelOutputs<T> step(const ModelInputs<T>& in, T soc_in, RegenHold<T>* hold = nullptr) const {
    ModelOutputs<T> out;  // every field is assigned below (no zeroing of 27 fields a step)
    const OperatingPoint op = operating_point(in, soc_in);
    std::uint16_t flags = op.flags;
    T a = op.accel;
    const T v = op.speed;
    const T aux = op.aux_power_W;
    const T soc = op.soc;
    const RoadLoadForces<T>& f = op.forces;
    const T force_req = op.force_req;
    const T motor_speed = op.motor_speed;
    const T wheel_speed = op.wheel_speed;
    const T v_oc = battery_.ocv_V(soc);
    BatteryLimits<T> lim = battery_.limits_at_ocv(v_oc);
    if (in.charge_limit_A >= T(0)) battery_.apply_charge_limit(in.charge_limit_A, v_oc, lim);
    T motor_torque = op.motor_torque;
    bool limited = op.torque_limited;  // the motor delivers less than the request
    out.requested_wheel_force_N = force_req;

    // Eq. 10-12 down to the battery, clamped by its limits (eq. 14-16).
    T mech = motor_torque * motor_speed;
    T em = T(0);
    T em_unlimited = T(0);  // regen before the charge limit (traction: unused)
    T regen_eff = T(0);
    if (motor_torque >= T(0)) {
      em = machine_.traction_power_W(motor_torque, motor_speed);
      const T p_batt = em * inv_inverter_efficiency_ + aux;
      if (p_batt > lim.max_power_W && motor_speed > T(0)) {
        // Largest traction torque the discharge limit leaves after the aux load.
        const T em_max = (lim.max_power_W - aux) * inverter_efficiency_;
        motor_torque = numerics::clamp(machine_.torque_for_traction_power_Nm(em_max, motor_speed), T(0), motor_torque);
        mech = motor_torque * motor_speed;
        em = machine_.traction_power_W(motor_torque, motor_speed);
        flags |= lim.discharge_flags;
        limited = true;
      }
    } else {
      RegenInputs<T> r = regen_inputs_at(op);
      em = hold != nullptr ? hold->electric_power_W(regen_, r) : regen_.electric_power_W(r);
      if (!(em <= T(0))) em = T(0);  // a regen block never makes the machine motor
      em_unlimited = em;
      const T p_batt = em * inverter_efficiency_ + aux;
      if (p_batt < lim.min_power_W && em < T(0)) {
        // Scale the regen torque back to what the charge limit takes; the rest brakes
        // by friction. P_EM is proportional to torque at a fixed operating point.
        const T scale = numerics::clamp((lim.min_power_W - aux) * inv_inverter_efficiency_ / em, T(0), T(1));
        motor_torque = motor_torque * scale;
        mech = motor_torque * motor_speed;
        r.motor_torque_Nm = motor_torque;
        em = regen_.electric_power_W(r);
        if (!(em <= T(0))) em = T(0);
        flags |= lim.charge_flags;
        limited = true;
      }
      regen_eff = mech < T(0) ? em / mech : T(0);
    }
    const T inverter = em >= T(0) ? em * inv_inverter_efficiency_ : em * inverter_efficiency_;
    const BatteryOperatingPoint<T> bat = battery_.solve_at_ocv(inverter + aux, v_oc, lim);
    flags |= bat.flags;

    // Achieved motion: traction cuts reduce the force and the acceleration; braking
    // beyond the motor goes to the friction brakes.
    const T wheel_torque = driveline_.wheel_torque_from_motor_Nm(motor_torque);
    const T motor_force = limited ? driveline_.wheel_force_N(wheel_torque) : force_req;
    T friction = T(0);
    T force = force_req;
    if (limited && force_req >= T(0)) {
      force = motor_force;
      a = road_.acceleration_m_s2(force - f.resistance());
    } else if (limited) {
      friction = force_req - motor_force;  // <= 0
      flags |= kFrictionBraking;
    }

    out.accel_m_s2 = a;
    out.wheel_force_N = force;
    out.friction_force_N = friction;
    out.wheel_torque_Nm = wheel_torque;
    out.wheel_speed_rad_s = wheel_speed;
    out.motor_torque_Nm = motor_torque;
    out.motor_speed_rad_s = motor_speed;
    out.mech_power_W = mech;
    out.em_power_W = em;
    out.inverter_power_W = inverter;
    out.inverter_power_unlimited_W = em_unlimited < T(0) ? em_unlimited * inverter_efficiency_ : inverter;
    out.aux_power_W = aux;
    out.battery_power_W = bat.power_W;
    out.battery_current_A = bat.current_A;
    out.battery_voltage_V = bat.voltage_V;
    out.ocv_V = v_oc;
    // Eq. 17: the two inverters share the DC link voltage.
    const T inv_v = bat.voltage_V > T(0) ? T(1) / bat.voltage_V : T(0);
    out.aux_current_A = aux * inv_v;
    out.motor_current_A = bat.current_A - out.aux_current_A;
    const T axle_power = wheel_torque * wheel_speed;
    out.loss_wheel_radius_W = axle_power - motor_force * v;
    out.loss_final_drive_W = mech - axle_power;
    out.loss_machine_W = em - mech;
    out.loss_inverter_W = inverter - em;
    out.loss_resistive_W = bat.resistive_loss_W;
    out.loss_friction_brake_W = -friction * v;
    out.regen_efficiency = regen_eff;
    out.flags = flags;
    return out;
  }

  const Battery<T>& battery() const { return battery_; }
  // The pack's resistance learnt in service: the power limit where the voltage sags (Battery).
  void set_battery_resistance(T r_ohm) { battery_.set_resistance(r_ohm); }
  const ElectricMachine<T>& machine() const { return machine_; }
  const RoadLoad<T>& road() const { return road_; }
  const Driveline<T>& driveline() const { return driveline_; }
  const Regen& regen() const { return regen_; }

 private:
  // The request after input checks, down to the motor's operating point (eq. 1-9 and the
  // envelope): shared by step() and regen_inputs().
  struct OperatingPoint {
    T speed, accel, aux_power_W, soc, battery_temperature_C;
    RoadLoadForces<T> forces;
    T force_req, wheel_speed, motor_speed, motor_torque;
    bool torque_limited;
    std::uint16_t flags;
  };

  OperatingPoint operating_point(const ModelInputs<T>& in, T soc) const {
    std::uint16_t flags = 0;
    T v = in.speed_m_s;
    T a = in.accel_m_s2;
    T grade = in.grade;
    T wind = in.wind_m_s;
    T aux = in.aux_power_W;
    T temp = in.battery_temperature_C;
    if (!(v >= T(0))) { v = T(0); flags |= kInputInvalid; }  // negative or NaN
    if (!(a == a)) { a = T(0); flags |= kInputInvalid; }
    if (!(grade == grade)) { grade = T(0); flags |= kInputInvalid; }
    if (!(wind == wind)) { wind = T(0); flags |= kInputInvalid; }
    if (!(aux >= T(0))) { aux = T(0); flags |= kInputInvalid; }
    if (!(temp == temp)) { temp = T(25); flags |= kInputInvalid; }
    if (!(soc >= T(0) && soc <= T(1))) { soc = numerics::clamp(soc, T(0), T(1)); flags |= kInputInvalid; }

    // Eq. 1-3. A bus at rest that is not pulling away is held by its brakes.
    RoadLoadForces<T> f = road_.forces(v, a, grade, wind);
    T force_req = f.total();
    if (!(v > T(0)) && !(a > T(0))) {
      force_req = T(0);
      a = T(0);
      f = RoadLoadForces<T>{T(0), T(0), T(0), T(0)};
    }

    // Eq. 4-9: the motor's operating point for this force.
    const T wheel_speed = driveline_.wheel_speed_rad_s(v);
    const T motor_speed = driveline_.motor_speed_rad_s(wheel_speed);
    T motor_torque = driveline_.motor_torque_Nm(driveline_.wheel_torque_Nm(force_req));

    // Envelope (Figure 5), both directions.
    const T torque_max = machine_.max_torque_Nm(motor_speed);
    if (machine_.over_speed(motor_speed)) flags |= kOverSpeed;
    bool limited = false;
    if (motor_torque > torque_max) {
      motor_torque = torque_max;
      flags |= kTorqueLimited;
      limited = true;
    } else if (motor_torque < -torque_max) {
      motor_torque = -torque_max;
      flags |= kTorqueLimited;
      limited = true;
    }
    return OperatingPoint{v,           a,           aux,          soc,     temp,  f, force_req,
                          wheel_speed, motor_speed, motor_torque, limited, flags};
  }

  RegenInputs<T> regen_inputs_at(const OperatingPoint& op) const {
    const T torque = op.motor_torque < T(0) ? op.motor_torque : T(0);
    return RegenInputs<T>{torque, op.motor_speed, machine_.willans_efficiency(-torque, op.motor_speed), op.soc,
                          op.battery_temperature_C};
  }

  RoadLoad<T> road_;
  Driveline<T> driveline_;
  ElectricMachine<T> machine_;
  Regen regen_;
  Battery<T> battery_;
  T inverter_efficiency_;
  T inv_inverter_efficiency_;
};

extern template class BusModel<double>;
extern template class BusModel<float>;

}  // namespace busrange::model
