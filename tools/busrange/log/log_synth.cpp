#include "tools/busrange/log/log_synth.hpp"

#include "dbc/busrange_dbc_bus.hpp"
#include "hal/log/candump_writer.hpp"

namespace busrange::logtool {
namespace {
namespace bus = busrange::dbc::bus;

// Triangle wave 0..amplitude..0 with the given period, in integer steps.
std::uint32_t triangle(std::uint64_t t, std::uint32_t period, std::uint32_t amplitude) {
  const std::uint64_t phase = t % period;
  const std::uint64_t half = period / 2;
  const std::uint64_t up = phase < half ? phase : period - phase;
  return static_cast<std::uint32_t>(up * amplitude / half);
}

template <typename M>
void put(hal::CanFrame& f, const typename M::Raw& raw) {
  f.id = M::kId;
  f.extended = M::kExtended;
  f.length = static_cast<std::uint8_t>(M::kLength);
  (void)bus::pack(raw, Span<std::uint8_t>(f.data.data(), M::kLength));
}

// The frame of input message `which` at time t_ms since the start (raws: docs/can.md).
void make_frame(int which, std::uint64_t t_ms, hal::CanFrame& f) {
  const std::uint32_t drive = triangle(t_ms, 90'000, 8000);  // 90 s accelerate/brake cycle
  const std::uint32_t jitter = static_cast<std::uint32_t>((t_ms * 2654435761u) >> 7) % 40;
  switch (which) {
    case 0: put<bus::BMS_BattCurrent>(f, {static_cast<std::uint16_t>(31000 + drive + jitter)}); break;
    case 1: put<bus::TractionInverter_Current>(f, {static_cast<std::uint16_t>(30000 + drive + jitter)}); break;
    case 2: put<bus::AuxInverter_Current>(f, {static_cast<std::uint16_t>(32400 + jitter)}); break;
    case 3: put<bus::DcDc_Voltage>(f, {static_cast<std::uint16_t>(32500 - drive / 4 + jitter)}); break;
    case 4: put<bus::PackMeter_Measure>(f, {static_cast<std::uint16_t>(32500 - drive / 4), static_cast<std::uint16_t>(drive)}); break;
    case 5: put<bus::VehicleSpeed>(f, {static_cast<std::uint16_t>(triangle(t_ms, 90'000, 60 * 256))}); break;
    case 6: put<bus::BMS_Limits>(f, {static_cast<std::uint16_t>(16000), static_cast<std::uint16_t>(8000)}); break;
    case 7: put<bus::BMS_Temperature>(f, {static_cast<std::uint16_t>(9700), static_cast<std::uint16_t>(9600), static_cast<std::uint16_t>(9900)}); break;
    case 8: put<bus::Body_Status>(f, {static_cast<std::uint8_t>(2), static_cast<std::uint16_t>(9400)}); break;
    default: put<bus::Route_Command>(f, {static_cast<std::uint16_t>(42), static_cast<std::uint16_t>(3000 - (t_ms / 1000) % 3000), static_cast<std::uint8_t>(0)}); break;
  }
}

}  // namespace

Status write_synth_log(const std::string& path, const SynthOptions& options, std::string& error) {
  // Cycle times from the DBC; each message starts 1 ms after the previous one so that
  // frames of one tick do not share a timestamp.
  const std::uint32_t cycle_ms[] = {
      bus::BMS_BattCurrent::kCycleTime_ms, bus::TractionInverter_Current::kCycleTime_ms,
      bus::AuxInverter_Current::kCycleTime_ms, bus::DcDc_Voltage::kCycleTime_ms,
      bus::PackMeter_Measure::kCycleTime_ms, bus::VehicleSpeed::kCycleTime_ms,
      bus::BMS_Limits::kCycleTime_ms, bus::BMS_Temperature::kCycleTime_ms,
      bus::Body_Status::kCycleTime_ms, bus::Route_Command::kCycleTime_ms};
  constexpr int kMessages = static_cast<int>(sizeof cycle_ms / sizeof cycle_ms[0]);
  hal::CandumpWriter writer;
  Status s = writer.open(path);
  if (s != Status::kOk) {
    error = writer.error();
    return s;
  }
  hal::CanFrame frame;
  std::uint64_t written = 0;
  for (std::uint64_t t_ms = 0; written < options.frames; ++t_ms) {
    for (int i = 0; i < kMessages && written < options.frames; ++i) {
      const std::uint64_t phase_ms = static_cast<std::uint64_t>(i);
      if (t_ms < phase_ms || (t_ms - phase_ms) % cycle_ms[i] != 0) continue;
      make_frame(i, t_ms, frame);
      frame.timestamp_us = options.start_us + static_cast<std::int64_t>(t_ms) * 1000;
      s = writer.write(frame, options.interface);
      if (s != Status::kOk) {
        error = s == Status::kInvalidArgument ? "interface name cannot be written: " + options.interface
                                              : writer.error();
        return s;
      }
      ++written;
    }
  }
  s = writer.close();
  if (s != Status::kOk) error = writer.error();
  return s;
}

}  // namespace busrange::logtool
