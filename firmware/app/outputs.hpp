// The estimator's CAN outputs (the Est_* messages of dbc/busrange.dbc, docs/can.md): one pure
// function per message makes its frame from the estimator's outputs, AliveCounter and Checksum
// included, so that what goes on the bus is testable without a bus. Each message's DBC comment
// names its function. OutputSlot says when a message is due and counts its AliveCounter; EcuApp
// sends the frames.
// Core code: no heap, no exceptions.
#pragma once

#include <cstdint>

#include "firmware/common/version.hpp"
#include "firmware/estimator/estimator.hpp"
#include "hal/can_frame.hpp"

namespace busrange::app {

using Scalar = float;  // the app's scalar: the ECU's FPU is single precision
using Outputs = estimator::EstimatorOutputs<Scalar>;

// Every make_est_* returns the classic 8-byte extended frame of its message: signals
// saturated to their DBC range (the nearest value the frame can hold), unused bits 1,
// AliveCounter = alive_counter (0..15; higher bits are dropped), Checksum = CRC-8 SAE J1850
// over the id and bytes 0..6. The timestamp is left 0: the sender stamps it.
// Those of the estimator's outputs take them in either scalar (T: float, or Fixed in the
// estimator's output units, estimator/units.hpp), defined for float and app::FixedScalar: a Fixed
// value goes into the frame's raw value by one integer rescale (round to nearest), no float.

// Est_Soc: measured and model SoC (%), the model's battery current.
template <typename T>
hal::CanFrame make_est_soc(const estimator::EstimatorOutputs<T>& o, std::uint8_t alive_counter);
// Est_Energy: energy consumed and regenerated (kWh) and distance (km) since the trip reset.
template <typename T>
hal::CanFrame make_est_energy(const estimator::EstimatorOutputs<T>& o, std::uint8_t alive_counter);
// Est_Consumption: trip and rolling-window consumption (kWh/km).
template <typename T>
hal::CanFrame make_est_consumption(const estimator::EstimatorOutputs<T>& o, std::uint8_t alive_counter);
// Est_Range: remaining range and its low/high band (km); all three NotAvailable when the
// estimator caught a non-finite range (o.range_valid false) or one is not finite here:
// never a valid-looking 0 km.
template <typename T>
hal::CanFrame make_est_range(const estimator::EstimatorOutputs<T>& o, std::uint8_t alive_counter);
// Est_Route: SoC at the route's end, energy to go, can-complete flag; with no route the flag
// is NotAvailable (raw 3, which the physical range [0|1] cannot express).
template <typename T>
hal::CanFrame make_est_route(const estimator::EstimatorOutputs<T>& o, std::uint8_t alive_counter);
// Est_Status: `faults` are the fault bits to report (EcuApp: every tick's since the last
// Est_Status, OR-ed), as flags and per-input masks (mask_bit); the current source now; the
// tick overruns so far (saturating at 65535).
template <typename T>
hal::CanFrame make_est_status(const estimator::EstimatorOutputs<T>& o, std::uint32_t faults,
                              const estimator::FaultCounters& counters, std::uint8_t alive_counter);
// Est_FaultCounters: fault events since power-up per kind (summed over the inputs) and the
// frames that did not decode, each saturating at 255.
hal::CanFrame make_est_fault_counters(const estimator::FaultCounters& counters,
                                      std::uint32_t decode_errors, std::uint8_t alive_counter);
// Est_Version: the firmware version (major in 4 bits) and the vehicle parameter hash.
hal::CanFrame make_est_version(const FirmwareVersion& version, std::uint32_t param_hash,
                               std::uint8_t alive_counter);

// Where the vehicle and estimator settings came from (Est_Diag ConfigSource).
enum class ConfigSource : std::uint8_t { kBuiltIn = 0, kGeneratedTable = 1, kFile = 2 };

// Est_Diag: non-finite outputs caught by sanitize plus `saturations` (fixed point: the values
// its arithmetic saturated, numerics::fixed_saturations(); 0 in floating point, which has inf
// instead) in NonFiniteCount, speed gaps bridged and flagged (each saturating at 255), where the
// settings came from.
hal::CanFrame make_est_diag(const estimator::FaultCounters& counters, ConfigSource source, std::uint8_t alive_counter,
                            std::uint32_t saturations = 0);

// Est_Status mask bit of each estimator input (docs/can.md order; bit 7: any other input).
std::uint8_t mask_bit(estimator::Signal s);

// When one Est_* message is next due, and its AliveCounter.
class OutputSlot {
 public:
  // True when the message is due at now_us; then the next transmission is scheduled one
  // cycle on. At start, after a gap of a cycle or more, and when the clock went back by more
  // than a cycle (else it would stay silent until the old time), it restarts from now_us.
  bool due(std::int64_t now_us, std::uint32_t cycle_ms);
  // This transmission's AliveCounter (0..15); the next one is one more, mod 16.
  std::uint8_t take_alive_counter();
  // When it is next due: due() is false exactly while next_us() - cycle <= now < next_us().
  std::int64_t next_us() const { return next_us_; }

 private:
  std::int64_t next_us_ = 0;
  std::uint8_t alive_counter_ = 0;
};

}  // namespace busrange::app
