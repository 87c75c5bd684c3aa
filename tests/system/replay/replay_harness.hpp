// Replay harness for the app-level tests: a candump log in memory, helpers that mutate
// it (drop a message, set a raw, add a step, move timestamps back), and a runner that
// ticks app::EcuApp on it the way busrange-ecu --replay does (ticks at the log's first
// timestamp + 10 ms steps; before a tick every frame stamped up to it is receivable).
// With follow_log_clock the tick clock is the log's: when the next frame is stamped more
// than 100 ms before the tick, the clock has stepped back and the next tick is at it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "dbc/busrange_dbc_bus.hpp"
#include "firmware/app/ecu_app.hpp"
#include "firmware/vehicle/vehicle_params.hpp"
#include "hal/can_bus.hpp"
#include "hal/log/candump_reader.hpp"
#include "hal/nv_storage.hpp"

namespace busrange::replaytest {

namespace bus = dbc::bus;
inline constexpr double kInf = std::numeric_limits<double>::infinity();

struct Log {
  std::vector<hal::CanFrame> frames;
  std::int64_t t0_us = 0;  // the first frame's timestamp (the log's epoch for the helpers)
  double rel_s(std::int64_t t_us) const { return static_cast<double>(t_us - t0_us) * 1e-6; }
  std::int64_t abs_us(double rel) const { return t0_us + static_cast<std::int64_t>(std::llround(rel * 1e6)); }
};

inline Log load_log(const std::string& path, double until_s = kInf) {
  Log log;
  hal::CandumpReader reader;
  if (reader.open(path) != Status::kOk) return log;
  hal::CanFrame f;
  std::string_view iface;
  while (reader.next(f, iface) == Status::kOk) {
    if (log.frames.empty()) log.t0_us = f.timestamp_us;
    if (log.rel_s(f.timestamp_us) > until_s) break;
    log.frames.push_back(f);
  }
  return log;
}

inline bool in_window(const Log& log, const hal::CanFrame& f, double from_s, double to_s) {
  const double t = log.rel_s(f.timestamp_us);
  return t >= from_s && t < to_s;
}

// Drops every frame of `id` stamped in [from_s, to_s).
inline void drop(Log& log, std::uint32_t id, double from_s, double to_s = kInf) {
  std::vector<hal::CanFrame> kept;
  kept.reserve(log.frames.size());
  for (const auto& f : log.frames) {
    if (!(f.id == id && in_window(log, f, from_s, to_s))) kept.push_back(f);
  }
  log.frames.swap(kept);
}

inline std::uint16_t get_u16(const hal::CanFrame& f, int byte) {
  return static_cast<std::uint16_t>(f.data[static_cast<std::size_t>(byte)] |
                                    (f.data[static_cast<std::size_t>(byte + 1)] << 8));
}
inline void put_u16(hal::CanFrame& f, int byte, std::uint16_t raw) {
  f.data[static_cast<std::size_t>(byte)] = static_cast<std::uint8_t>(raw & 0xFFu);
  f.data[static_cast<std::size_t>(byte + 1)] = static_cast<std::uint8_t>(raw >> 8);
}

// Sets the Intel 16-bit raw at `byte` of every frame of `id` in [from_s, to_s).
inline void set_raw16(Log& log, std::uint32_t id, int byte, std::uint16_t raw, double from_s, double to_s = kInf) {
  for (auto& f : log.frames) {
    if (f.id == id && in_window(log, f, from_s, to_s)) put_u16(f, byte, raw);
  }
}

// Adds `delta` raw steps (saturated to 0..0xFAFF) to the 16-bit raw from `from_s` on.
inline void add_step16(Log& log, std::uint32_t id, int byte, int delta, double from_s, double to_s = kInf) {
  for (auto& f : log.frames) {
    if (f.id != id || !in_window(log, f, from_s, to_s)) continue;
    const int v = static_cast<int>(get_u16(f, byte)) + delta;
    put_u16(f, byte, static_cast<std::uint16_t>(v < 0 ? 0 : v > 0xFAFF ? 0xFAFF : v));
  }
}

// The log's clock steps back: every frame from `from_s` on is stamped `back_s` earlier.
inline void time_back(Log& log, double from_s, double back_s) {
  const auto back_us = static_cast<std::int64_t>(std::llround(back_s * 1e6));
  for (auto& f : log.frames) {
    if (log.rel_s(f.timestamp_us) >= from_s) f.timestamp_us -= back_us;
  }
  if (from_s <= 0) log.t0_us -= back_us;
}

// The frames stamped in [from_us, to_us) (absolute), as a log of their own.
inline Log slice(const Log& log, std::int64_t from_us, std::int64_t to_us) {
  Log out;
  for (const auto& f : log.frames) {
    if (f.timestamp_us >= from_us && f.timestamp_us < to_us) out.frames.push_back(f);
  }
  out.t0_us = out.frames.empty() ? from_us : out.frames.front().timestamp_us;
  return out;
}

// Last frame of `id` stamped before `t_s` (relative); -1 if none.
inline double last_before(const Log& log, std::uint32_t id, double t_s) {
  double last = -1;
  for (const auto& f : log.frames) {
    if (f.id == id && log.rel_s(f.timestamp_us) < t_s) last = log.rel_s(f.timestamp_us);
  }
  return last;
}

// A CanBus over the frames of a Log: frames stamped up to now() are receivable, in log
// order (a frame from the past is delivered at once); what the app sends is kept.
class VectorBus final : public hal::CanBus {
 public:
  explicit VectorBus(const std::vector<hal::CanFrame>& frames) : frames_(frames) {}
  void set_now(std::int64_t t_us) { now_us_ = t_us; }
  std::size_t position() const { return next_; }
  std::vector<hal::CanFrame> sent;
  bool keep_sent = true;
  std::uint64_t sent_count = 0;

 private:
  Status do_send(const hal::CanFrame& f) override {
    ++sent_count;
    if (keep_sent) sent.push_back(f);
    return Status::kOk;
  }
  Status do_receive(hal::CanFrame& f, std::uint32_t) override {
    if (next_ >= frames_.size()) return Status::kEndOfStream;
    if (frames_[next_].timestamp_us > now_us_) return Status::kWouldBlock;
    f = frames_[next_++];
    return Status::kOk;
  }
  Status do_set_filters(Span<const hal::CanFilter>) override { return Status::kOk; }
  const std::vector<hal::CanFrame>& frames_;
  std::size_t next_ = 0;
  std::int64_t now_us_ = 0;
};

// What the estimator said after each tick.
struct TickRecord {
  std::int64_t t_us;
  std::uint32_t faults;
  estimator::CurrentSource source;
  float soc, soc_model, model_current_A, consumed_kWh, regenerated_kWh, range_km, range_low_km, range_high_km;
};

struct Replay {
  std::vector<hal::CanFrame> out;
  std::vector<TickRecord> ticks;
  std::int64_t end_us = 0;
  Status power_up = Status::kOk;  // EcuApp::power_up (kNotFound: nothing was stored)
  Status save = Status::kOk;      // EcuApp::save at the end, when asked
};

struct RunOptions {
  hal::NvStorage* nv = nullptr;  // null: nothing stored
  bool follow_log_clock = false;
  std::int64_t start_us = 0;     // 0: the first frame's time
  bool save_at_end = true;       // as busrange-ecu does when the log ends
};

inline Replay run(const Log& log, const RunOptions& opt = {}) {
  Replay r;
  VectorBus can(log.frames);
  hal::MemoryNvStorage<estimator::kNvStorageSize> no_nv;
  hal::NvStorage& nv = opt.nv != nullptr ? *opt.nv : no_nv;
  app::EcuApp app(kXcelsiorCharge40, can, nv);
  std::int64_t t = opt.start_us != 0 ? opt.start_us : log.t0_us;
  const double span_s = log.frames.empty() ? 0.0 : log.rel_s(log.frames.back().timestamp_us);
  r.ticks.reserve(static_cast<std::size_t>(std::fmax(span_s, 0.0) * 100 + 10));
  can.set_now(t);
  r.power_up = app.power_up(t);
  for (;;) {
    can.set_now(t);
    const Status s = app.tick(t);
    const auto& o = app.estimator().outputs();
    r.ticks.push_back({t, o.faults, o.current_source, o.soc, o.soc_model, o.model_current_A, o.consumed_kWh,
                       o.regenerated_kWh, o.range_km, o.range_low_km, o.range_high_km});
    if (s == Status::kEndOfStream) break;
    t += app::kTickPeriod_us;
    if (opt.follow_log_clock && can.position() < log.frames.size() &&
        log.frames[can.position()].timestamp_us < t - 100'000) {
      t = log.frames[can.position()].timestamp_us;
    }
  }
  if (opt.save_at_end) r.save = app.save(t);
  r.end_us = t;
  r.out = std::move(can.sent);
  return r;
}

template <typename M>
std::vector<std::pair<std::int64_t, M>> decoded(const Replay& r) {
  std::vector<std::pair<std::int64_t, M>> v;
  for (const auto& f : r.out) {
    if (f.id != M::kId) continue;
    M m{};
    (void)bus::decode(Span<const std::uint8_t>(f.data.data(), f.length), m);
    v.emplace_back(f.timestamp_us, m);
  }
  return v;
}

// The truth CSV of busrange vbus (docs/vbus.md): time_s (relative to the log's epoch) and soc.
struct Truth {
  std::vector<double> t, soc, key_on;
  static constexpr std::int64_t kEpoch_us = 1'700'000'000'000'000;  // ScenarioConfig::epoch_us
  // SoC (0..1) at the absolute time t_us, linear between rows.
  double soc_at(std::int64_t t_us) const {
    const double x = static_cast<double>(t_us - kEpoch_us) * 1e-6;
    if (t.empty()) return NAN;
    const auto it = std::lower_bound(t.begin(), t.end(), x);
    if (it == t.begin()) return soc.front();
    if (it == t.end()) return soc.back();
    const auto i = static_cast<std::size_t>(it - t.begin());
    const double w = (x - t[i - 1]) / (t[i] - t[i - 1]);
    return soc[i - 1] + w * (soc[i] - soc[i - 1]);
  }
};

inline Truth load_truth(const std::string& path) {
  Truth tr;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  int soc_col = -1, key_col = -1, col = 0;
  std::stringstream hs(line);
  for (std::string name; std::getline(hs, name, ','); ++col) {
    if (name == "soc") soc_col = col;
    if (name == "key_on") key_col = col;
  }
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::string cell;
    double t = 0, soc = 0, key = 0;
    for (int c = 0; std::getline(ls, cell, ','); ++c) {
      if (c == 0) t = std::stod(cell);
      if (c == soc_col) soc = std::stod(cell);
      if (c == key_col) key = std::stod(cell);
    }
    tr.t.push_back(t);
    tr.soc.push_back(soc);
    tr.key_on.push_back(key);
  }
  return tr;
}

}  // namespace busrange::replaytest
