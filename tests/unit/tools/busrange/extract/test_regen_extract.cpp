// busrange extract (tools/busrange/extract): eq. 20 and the target P_EM on hand-made logs
// whose kept samples are worked out by hand, the Coulomb-count and truth SoC, gaps, the
// errors; theta bit for bit what a BusModel step passes its regen block; the bundled dyno
// log end to end; the CSV as busrange-train reads it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "dbc/busrange_dbc_bus.hpp"
#include "firmware/model/bus_model.hpp"
#include "firmware/model/regen_block.hpp"
#include "hal/log/candump_writer.hpp"
#include "tools/busrange/extract/regen_extract.hpp"
#include "tools/train/dataset.hpp"

using namespace busrange;
using namespace busrange::extract;
namespace bus = busrange::dbc::bus;

namespace {

const std::string kDataDir = BUSRANGE_DATA_DIR;
constexpr std::int64_t kEpoch_us = 1700000000000000;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string temp_path(const std::string& name) { return ::testing::TempDir() + "/regen_extract_" + name; }

void write_text(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A dyno-like log made by hand: every 10 ms the four fast signals (constant), every 100 ms
// a speed sample, every 1 s the pack meter and the temperature. The speed follows
// `interval_accel`: v_k+1 = v_k + a_k x 0.1 s.
struct LogSpec {
  std::vector<double> interval_accel;
  double v0_m_s = 10.0;
  double motor_current_A = -50.0;
  double dc_voltage_V = 600.0;
  double battery_current_A = -40.0;
  double aux_current_A = 8.0;
  double temperature_C = 25.0;
  bool pack_meter = true;
  double pack_voltage_V = 3.7491 * 141;  // the default bus's OCV at SoC 0.5
  double pack_abs_current_A = 5.0;
  std::vector<std::size_t> drop_speed;  // speed samples not sent (a gap)
};

template <typename Msg>
void put(hal::CandumpWriter& w, const Msg& m, std::int64_t t_us) {
  hal::CanFrame f;
  f.id = Msg::kId;
  f.extended = Msg::kExtended;
  f.length = static_cast<std::uint8_t>(Msg::kLength);
  f.timestamp_us = t_us;
  ASSERT_EQ(bus::encode(m, Span<std::uint8_t>(f.data.data(), Msg::kLength)), Status::kOk);
  ASSERT_EQ(w.write(f, "can0"), Status::kOk);
}

// The speeds the spec gives at each sample (m/s).
std::vector<double> speeds_of(const LogSpec& s) {
  std::vector<double> v{s.v0_m_s};
  for (double a : s.interval_accel) v.push_back(v.back() + a * 0.1);
  return v;
}

std::string write_log(const std::string& name, const LogSpec& s) {
  const std::string path = temp_path(name);
  hal::CandumpWriter w;
  EXPECT_EQ(w.open(path), Status::kOk);
  const std::vector<double> v = speeds_of(s);
  const std::size_t ticks = (v.size() - 1) * 10 + 1;
  for (std::size_t i = 0; i < ticks; ++i) {
    const std::int64_t t = kEpoch_us + static_cast<std::int64_t>(i) * 10000;
    bus::BMS_BattCurrent b{};
    b.BattCurrent_A = static_cast<float>(s.battery_current_A);
    put(w, b, t);
    bus::TractionInverter_Current m{};
    m.MotorInverterCurrent_A = static_cast<float>(s.motor_current_A);
    put(w, m, t + 250);
    bus::AuxInverter_Current a{};
    a.AuxInverterCurrent_A = static_cast<float>(s.aux_current_A);
    put(w, a, t + 500);
    bus::DcDc_Voltage d{};
    d.DcDcVoltage_V = static_cast<float>(s.dc_voltage_V);
    put(w, d, t + 750);
    if (i % 100 == 0 && s.pack_meter) {
      bus::PackMeter_Measure p{};
      p.PackVoltage_V = static_cast<float>(s.pack_voltage_V);
      p.PackAbsCurrent_A = static_cast<float>(s.pack_abs_current_A);
      put(w, p, t + 1000);
    }
    const std::size_t k = i / 10;
    if (i % 10 == 0 && std::find(s.drop_speed.begin(), s.drop_speed.end(), k) == s.drop_speed.end()) {
      bus::VehicleSpeed sp{};
      sp.VehicleSpeed_kph = static_cast<float>(v[k] * 3.6);
      put(w, sp, t + 1250);
    }
    if (i % 100 == 0) {
      bus::BMS_Temperature tm{};
      tm.BattTemp_degC = static_cast<float>(s.temperature_C);
      tm.BattTempMin_degC = static_cast<float>(s.temperature_C - 1.5);
      tm.BattTempMax_degC = static_cast<float>(s.temperature_C + 2.5);
      put(w, tm, t + 1500);
    }
  }
  EXPECT_EQ(w.close(), Status::kOk);
  return path;
}

// The time of speed sample k in a hand-made log.
std::int64_t speed_time_us(std::size_t k) { return kEpoch_us + static_cast<std::int64_t>(k) * 100000 + 1250; }

std::vector<double> repeat(std::size_t n, double a) { return std::vector<double>(n, a); }
void append(std::vector<double>& to, const std::vector<double>& more) { to.insert(to.end(), more.begin(), more.end()); }

// The eq. 20 log: a 3-interval block at -0.6 m/s^2 (4 samples decelerate), a 2-interval
// block (3 samples), 20 intervals at -0.1, constant speed around them.
LogSpec eq20_spec() {
  LogSpec s;
  append(s.interval_accel, repeat(30, 0.0));   // samples 0..30 at 10 m/s
  append(s.interval_accel, repeat(3, -0.6));   // intervals 30, 31, 32
  append(s.interval_accel, repeat(20, 0.0));   // 33..52
  append(s.interval_accel, repeat(2, -0.6));   // intervals 53, 54
  append(s.interval_accel, repeat(20, 0.0));   // 55..74
  append(s.interval_accel, repeat(20, -0.1));  // 75..94
  append(s.interval_accel, repeat(20, 0.0));   // 95..114: 116 samples
  return s;
}

// Records the regen block's inputs as a BusModel step passes them.
struct RecordingRegen {
  explicit RecordingRegen(const VehicleParams& p, std::vector<model::RegenInputs<double>>* log)
      : table(p), calls(log) {}
  double electric_power_W(const model::RegenInputs<double>& in) const {
    calls->push_back(in);
    return table.electric_power_W(in);
  }
  model::RegenEfficiencyTable<double> table;
  std::vector<model::RegenInputs<double>>* calls;
};

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Theta of every kept sample against the first regen call of a BusModel step on the same
// model inputs and SoC: bit for bit, in the input set's order.
void expect_theta_is_what_step_passes(const LogResult& r, const ExtractOptions& o) {
  std::vector<model::RegenInputs<double>> calls;
  const model::BusModel<double, RecordingRegen> model(o.vehicle, RecordingRegen(o.vehicle, &calls));
  std::size_t mismatches = 0;
  for (const Sample& s : r.samples) {
    calls.clear();
    static_cast<void>(model.step(s.model_inputs, s.soc));  // only the regen calls are wanted
    ASSERT_FALSE(calls.empty()) << "a kept sample on which step does not regenerate, t = " << s.time_us;
    std::array<double, kMaxInputs> x{};
    if (o.inputs == InputSet::kThesis) {
      const auto f = model::regen_features<double, 3>(calls.front());
      std::copy(f.begin(), f.end(), x.begin());
    } else {
      const auto f = model::regen_features<double, 5>(calls.front());
      std::copy(f.begin(), f.end(), x.begin());
    }
    for (std::size_t i = 0; i < input_count(o.inputs); ++i) mismatches += same_bits(x[i], s.theta[i]) ? 0 : 1;
  }
  EXPECT_EQ(mismatches, 0u);
}

LogResult extract_ok(const std::string& log, const std::string& truth, const ExtractOptions& o) {
  LogResult r;
  std::string error;
  EXPECT_EQ(extract_log(log, truth, o, r, error), Status::kOk) << error;
  return r;
}

TEST(ExtractEq20, RunsOfAtLeastCountByHand) {
  //                         0     1     2     3     4     5     6     7     8     9    10    11    12    13    14
  const std::vector<double> a{0.0, -0.3, -0.3, -0.3, -0.3, -0.1, -0.3, -0.3, -0.3, kNaN, -0.2, -0.5, -0.5, -0.5, 0.1};
  const std::vector<bool> keep = sustained_deceleration(a, -0.2, 4);
  // 1-4: a run of 4 (kept); 6-8: 3 (not); 10-13: 4 with a == threshold at 10 (kept); NaN ends a run.
  const std::vector<bool> expected{false, true,  true,  true, true, false, false, false,
                                   false, false, true,  true, true, true,  false};
  EXPECT_EQ(keep, expected);
  EXPECT_EQ(sustained_deceleration(a, -0.2, 5), std::vector<bool>(a.size(), false));
  const std::vector<bool> three = sustained_deceleration(a, -0.2, 3);
  EXPECT_TRUE(three[6] && three[7] && three[8]);
  EXPECT_EQ(sustained_deceleration({}, -0.2, 4).size(), 0u);
}

// Eq. 20 with the default filter: interval accelerations 3 5 6 6 5 3 (/28) around each
// sample. The 3-interval block at -0.6 starting at interval 30 gives samples 29..34 the
// weights 8, 14, 17, 17, 14, 8: a = -0.171, -0.300, -0.364, -0.364, -0.300, -0.171, so
// 30..33 decelerate (4 in a row: kept). The 2-interval block at 53 gives 52..56 the weights
// 8, 11, 12, 11, 8: 53..55 decelerate, 3 in a row: not sustained. The -0.1 block never
// reaches -0.2. Three samples at each end have no 7-sample window.
TEST(ExtractHandLog, Eq20KeepsTheSustainedBlockOnly) {
  const std::string log = write_log("eq20.log", eq20_spec());
  ExtractOptions o;
  const LogResult r = extract_ok(log, "", o);
  EXPECT_EQ(r.counts.speed_samples, 116u);
  EXPECT_EQ(r.counts.no_accel, 6u);
  EXPECT_EQ(r.counts.not_sustained, 3u);
  EXPECT_EQ(r.counts.kept, 4u);
  EXPECT_EQ(r.counts.not_decelerating, 116u - 6 - 3 - 4);
  EXPECT_EQ(r.counts.standstill + r.counts.no_signal + r.counts.not_in_regen + r.counts.measured_traction +
                r.counts.non_finite,
            0u);
  EXPECT_EQ(r.counts.kept + r.counts.rejected(), r.counts.speed_samples);
  ASSERT_EQ(r.samples.size(), 4u);
  const double expected_a[4] = {-0.6 * 14 / 28, -0.6 * 17 / 28, -0.6 * 17 / 28, -0.6 * 14 / 28};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(r.samples[i].time_us, speed_time_us(30 + i));
    // 1/256 km/h speed steps move a 7-sample slope by at most 0.0023 m/s^2.
    EXPECT_NEAR(r.samples[i].model_inputs.accel_m_s2, expected_a[i], 0.003) << i;
  }
  // The default filter by its name, and the two others (their weights give the same runs:
  // slope5 2 3 3 2 (/10), central3 1 1 (/2)).
  for (AccelFilter f : {AccelFilter::kSlope5, AccelFilter::kCentral3}) {
    o.accel_filter = f;
    const LogResult rf = extract_ok(log, "", o);
    EXPECT_EQ(rf.counts.kept, 4u) << to_string(f);
    EXPECT_EQ(rf.counts.not_sustained, 3u) << to_string(f);
    EXPECT_EQ(rf.counts.no_accel, f == AccelFilter::kSlope5 ? 4u : 2u) << to_string(f);
    ASSERT_EQ(rf.samples.size(), 4u);
    EXPECT_EQ(rf.samples.front().time_us, speed_time_us(30));
  }
  // Eq. 20 with its options: 3 in a row keeps block B too; 5 keeps nothing.
  o.accel_filter = AccelFilter::kSlope7;
  o.decel_count = 3;
  EXPECT_EQ(extract_ok(log, "", o).counts.kept, 7u);
  o.decel_count = 5;
  EXPECT_EQ(extract_ok(log, "", o).counts.kept, 0u);
  // A threshold of -0.35 leaves the two -0.364 samples of block A, 2 in a row.
  o.decel_count = 2;
  o.decel_threshold_m_s2 = -0.35;
  const LogResult r35 = extract_ok(log, "", o);
  EXPECT_EQ(r35.counts.kept, 2u);
}

// P_EM = I_M V / eta_inv: -50 A at 600 V through the default bus's 0.95 inverter.
TEST(ExtractHandLog, TargetIsInverterPowerOverEfficiency) {
  const std::string log = write_log("target.log", eq20_spec());
  ExtractOptions o;
  const LogResult r = extract_ok(log, "", o);
  ASSERT_EQ(r.samples.size(), 4u);
  for (const Sample& s : r.samples) {
    EXPECT_NEAR(s.p_em_W, -50.0 * 600.0 / 0.95, 1e-6);
    EXPECT_NEAR(s.motor_current_A, -50.0, 1e-9);
    EXPECT_NEAR(s.dc_voltage_V, 600.0, 1e-9);
    // The table's P_EM at theta: eta_regen(SoC 0.5) = 0.776 of T omega (the bundled table is
    // flat below 0.85).
    EXPECT_NEAR(s.pbm_p_em_W, 0.776 * s.theta[0] * s.theta[1], 1e-6);
  }
  // Another inverter efficiency moves the target by its ratio.
  o.vehicle.inverter_efficiency = 0.8;
  const LogResult r8 = extract_ok(log, "", o);
  ASSERT_EQ(r8.samples.size(), 4u);
  EXPECT_NEAR(r8.samples[0].p_em_W, -50.0 * 600.0 / 0.8, 1e-6);
  // A measured traction current is no regen target.
  LogSpec traction = eq20_spec();
  traction.motor_current_A = 20.0;
  const LogResult rt = extract_ok(write_log("traction.log", traction), "", ExtractOptions{});
  EXPECT_EQ(rt.counts.kept, 0u);
  EXPECT_EQ(rt.counts.measured_traction, 4u);
}

// SoC without a truth: the pack meter's first voltage at |I| <= 20 A is the OCV (the
// default bus's table gives 0.5 at 3.7491 V x 141), then -40 A charges 4 A s per 100 ms.
TEST(ExtractHandLog, CoulombCountFromTheOcv) {
  const std::string log = write_log("coulomb.log", eq20_spec());
  const ExtractOptions o;
  const LogResult r = extract_ok(log, "", o);
  EXPECT_EQ(r.soc_source, SocSource::kCoulomb);
  EXPECT_STREQ(r.ocv_message, "PackMeter_Measure");
  EXPECT_NEAR(r.initial_soc, 0.5, 2e-4);  // the pack meter's 0.02 V steps
  ASSERT_EQ(r.samples.size(), 4u);
  const double capacity_As = o.vehicle.capacity_Ah * 3600.0;
  for (std::size_t i = 0; i < 4; ++i) {
    const double k = 30.0 + static_cast<double>(i);
    EXPECT_NEAR(r.samples[i].soc, r.initial_soc + 4.0 * k / capacity_As, 1e-12) << i;
    EXPECT_EQ(r.samples[i].theta[3], r.samples[i].soc);  // extended inputs: SoC, then temperature
    EXPECT_EQ(r.samples[i].theta[4], 25.0);
  }
  // Without a voltage at low current there is nothing to start the count from.
  LogSpec no_meter = eq20_spec();
  no_meter.pack_meter = false;  // and the BMS current is 40 A: no DcDc_Voltage at low current either
  LogResult bad;
  std::string error;
  EXPECT_EQ(extract_log(write_log("no_ocv.log", no_meter), "", o, bad, error), Status::kParseError);
  EXPECT_NE(error.find("no_ocv.log"), std::string::npos) << error;
  // The DC link voltage at a low BMS current serves when there is no pack meter.
  no_meter.battery_current_A = 3.0;
  no_meter.dc_voltage_V = 3.7491 * 141;
  const LogResult dc = extract_ok(write_log("dc_ocv.log", no_meter), "", o);
  EXPECT_STREQ(dc.ocv_message, "DcDc_Voltage");
  EXPECT_NEAR(dc.initial_soc, 0.5, 2e-4);
}

// The truth's time_s counts from the run's start; its first row is the log's first frame
// (vbus writes both from the first step). Here that is 0.25 s: SoC 0.8 - 0.001 time_s.
TEST(ExtractHandLog, SocFromTheTruth) {
  const LogSpec spec = eq20_spec();
  const std::string log = write_log("truth.log", spec);
  const std::vector<double> v = speeds_of(spec);
  std::string truth = "time_s,speed_m_s,soc\n";
  for (std::size_t k = 0; k <= 24; ++k) {  // every 0.5 s
    const double t = 0.25 + 0.5 * static_cast<double>(k);
    char row[96];
    std::snprintf(row, sizeof row, "%.2f,%.4f,%.7f\n", t, v[std::min<std::size_t>(5 * k, v.size() - 1)],
                  0.8 - 0.001 * t);
    truth += row;
  }
  const std::string truth_path = temp_path("truth.csv");
  write_text(truth_path, truth);
  const LogResult r = extract_ok(log, truth_path, ExtractOptions{});
  EXPECT_EQ(r.soc_source, SocSource::kTruth);
  EXPECT_NEAR(r.initial_soc, 0.8 - 0.001 * 0.25, 1e-12);
  ASSERT_EQ(r.samples.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    const double t = 0.25 + static_cast<double>(speed_time_us(30 + i) - kEpoch_us) * 1e-6;
    EXPECT_NEAR(r.samples[i].soc, 0.8 - 0.001 * t, 1e-9) << i;
  }
  // A truth whose speed is not the log's is refused: not its run.
  std::string other = "time_s,speed_m_s,soc\n0,0,0.8\n20,0,0.78\n";
  write_text(truth_path, other);
  LogResult bad;
  std::string error;
  EXPECT_EQ(extract_log(log, truth_path, ExtractOptions{}, bad, error), Status::kParseError);
  EXPECT_NE(error.find("not the truth of this log"), std::string::npos) << error;
}

// A speed gap (two frames missing: 300 ms) takes the acceleration from the six samples
// whose 7-sample window spans it; three at each end have none either.
TEST(ExtractHandLog, GapHasNoAcceleration) {
  LogSpec s;
  s.interval_accel = repeat(40, -0.5);  // 41 samples, 10 -> 8 m/s
  s.drop_speed = {20, 21};
  const LogResult r = extract_ok(write_log("gap.log", s), "", ExtractOptions{});
  EXPECT_EQ(r.counts.speed_samples, 39u);
  EXPECT_EQ(r.counts.no_accel, 12u);
  EXPECT_EQ(r.counts.kept, 27u);
  for (const Sample& x : r.samples) EXPECT_NEAR(x.model_inputs.accel_m_s2, -0.5, 0.003);
}

TEST(ExtractHandLog, ThetaIsWhatStepPasses) {
  const std::string log = write_log("theta.log", eq20_spec());
  for (InputSet inputs : {InputSet::kExtended, InputSet::kThesis}) {
    ExtractOptions o;
    o.inputs = inputs;
    const LogResult r = extract_ok(log, "", o);
    ASSERT_EQ(r.samples.size(), 4u);
    expect_theta_is_what_step_passes(r, o);
  }
}

// The bundled dyno log and its truth, end to end.
TEST(ExtractDynoLog, BundledDynoLog) {
  const std::string log = kDataDir + "/logs/dyno_seed1.log.gz";
  const std::string truth = kDataDir + "/logs/dyno_seed1_truth.csv";
  const ExtractOptions o;
  const LogResult r = extract_ok(log, truth, o);
  const Counts& c = r.counts;
  EXPECT_EQ(c.speed_samples, 11001u);  // 1100 s at 100 ms
  EXPECT_EQ(c.kept + c.rejected(), c.speed_samples);
  EXPECT_GT(c.kept, 3000u);  // 17 coast-downs of 0.4 m/s^2: 4780 measured
  EXPECT_LT(c.kept, 6000u);
  EXPECT_EQ(c.no_signal + c.non_finite, 0u);
  ASSERT_EQ(r.samples.size(), c.kept);

  // Every target regenerates and is finite; the measured P_EM is within 5 % of the model's
  // mechanical power T omega for most samples (the model's torque comes from the measured
  // acceleration, 0.02 m/s^2 of noise, and the plant's road load is not the model's), and
  // in sum a share of it: the plant's machine and regen fade at low speed lose some.
  std::size_t within = 0;
  double p_sum = 0, mech_sum = 0;
  for (const Sample& s : r.samples) {
    for (std::size_t i = 0; i < input_count(o.inputs); ++i) ASSERT_TRUE(std::isfinite(s.theta[i]));
    ASSERT_TRUE(std::isfinite(s.p_em_W));
    ASSERT_LE(s.p_em_W, 0.0);
    ASSERT_LT(s.theta[0], 0.0);  // regen torque
    ASSERT_GT(s.theta[1], 0.0);
    const double mech = s.theta[0] * s.theta[1];
    within += s.p_em_W >= 1.05 * mech ? 1 : 0;
    p_sum += s.p_em_W;
    mech_sum += mech;
    EXPECT_GE(s.soc, 0.80);  // the run starts at 0.85 and regenerates little
    EXPECT_LE(s.soc, 0.86);
  }
  EXPECT_GT(static_cast<double>(within), 0.9 * static_cast<double>(r.samples.size()));
  const double share = p_sum / mech_sum;  // 0.91 measured
  EXPECT_GT(share, 0.86);
  EXPECT_LT(share, 1.0);
  const Means m = means_of(r, o.inputs);
  EXPECT_LT(m.p_em_W, 0.0);
  EXPECT_LT(m.pbm_p_em_W, 0.0);
  EXPECT_GT(m.p_em_W / m.pbm_p_em_W, 0.9);  // 1.035 measured
  EXPECT_LT(m.p_em_W / m.pbm_p_em_W, 1.2);
  expect_theta_is_what_step_passes(r, o);

  // Theta ties back to the log: each sample's speed is its VehicleSpeed frame's and its
  // acceleration the filter's at that frame.
  DecodedLog decoded;
  std::string error;
  ASSERT_EQ(decode_log(log, decoded, error), Status::kOk) << error;
  const std::vector<double> a = acceleration_m_s2(decoded.speed, o.accel_filter, decoded.speed_period_s);
  std::map<std::int64_t, std::size_t> index;
  for (std::size_t k = 0; k < decoded.speed.size(); ++k) index[decoded.speed[k].time_us] = k;
  for (const Sample& s : r.samples) {
    const std::size_t k = index.at(s.time_us);
    ASSERT_EQ(s.model_inputs.speed_m_s, decoded.speed[k].speed_m_s);
    ASSERT_EQ(s.model_inputs.accel_m_s2, a[k]);
  }
}

// The filter against the plant's own acceleration needs the truth at every step; the
// bundled truth has a row per 0.5 s, enough for its noise at constant speed: the cruise
// before the first coast-down (speed constant, a = 0 in the truth, 20-27 s).
TEST(ExtractDynoLog, AccelerationNoiseAtCruise) {
  DecodedLog d;
  std::string error;
  ASSERT_EQ(decode_log(kDataDir + "/logs/dyno_seed1.log.gz", d, error), Status::kOk) << error;
  for (auto [filter, expected] : {std::pair{AccelFilter::kSlope7, 0.020}, std::pair{AccelFilter::kSlope5, 0.032},
                                  std::pair{AccelFilter::kCentral3, 0.071}}) {
    const std::vector<double> a = acceleration_m_s2(d.speed, filter, d.speed_period_s);
    double sq = 0;
    std::size_t n = 0;
    for (std::size_t k = 0; k < d.speed.size(); ++k) {
      const double t = static_cast<double>(d.speed[k].time_us - d.first_us) * 1e-6;
      if (t < 20.0 || t > 27.0) continue;
      sq += a[k] * a[k];
      ++n;
    }
    const double rms = std::sqrt(sq / static_cast<double>(n));
    // Speed noise 0.01 m/s per sample: sigma sqrt(sum w^2) / dt; within a factor of 1.6.
    EXPECT_GT(rms, expected / 1.6) << to_string(filter);
    EXPECT_LT(rms, expected * 1.6) << to_string(filter);
  }
}

// The CSV is what busrange-train --data reads: the same numbers, bit for bit.
TEST(ExtractCsv, ReadsBackThroughTheTrainer) {
  const std::string log = write_log("csv.log", eq20_spec());
  for (InputSet inputs : {InputSet::kExtended, InputSet::kThesis}) {
    ExtractOptions o;
    o.inputs = inputs;
    // Three logs of 4 samples: the trainer takes 10 at least (its 8/2 split).
    const std::vector<LogResult> results{extract_ok(log, "", o), extract_ok(log, "", o), extract_ok(log, "", o)};
    const std::string path = temp_path(std::string("train_") + to_string(inputs) + ".csv");
    std::string error;
    ASSERT_EQ(write_training_csv(path, inputs, results, error), Status::kOk) << error;
    const std::string text = read_text(path);
    EXPECT_EQ(text.substr(0, text.find('\n')), inputs == InputSet::kThesis
                                                   ? "torque_Nm,speed_rad_s,eta_em,p_em_W"
                                                   : "torque_Nm,speed_rad_s,eta_em,soc,battery_temp_C,p_em_W");
    train::Dataset d;
    ASSERT_EQ(train::read_dataset_csv(path, d, error), Status::kOk) << error;
    ASSERT_EQ(d.inputs, input_count(inputs));
    ASSERT_EQ(d.size(), 12u);
    for (std::size_t k = 0; k < d.size(); ++k) {
      const Sample& s = results[k / 4].samples[k % 4];
      for (std::size_t i = 0; i < d.inputs; ++i) EXPECT_TRUE(same_bits(d.input(k)[i], s.theta[i]));
      EXPECT_TRUE(same_bits(d.output(k)[0], s.p_em_W));
    }
  }
  std::string error;
  EXPECT_EQ(write_training_csv(temp_path("no_such_folder/out.csv"), InputSet::kExtended, {}, error),
            Status::kNotFound);
  EXPECT_NE(error.find("no_such_folder/out.csv"), std::string::npos) << error;
}

TEST(ExtractTruth, ErrorsNameFileAndLine) {
  Truth t;
  std::string error;
  EXPECT_EQ(read_truth_csv(temp_path("missing_truth.csv"), t, error), Status::kNotFound);
  const std::string path = temp_path("bad_truth.csv");
  write_text(path, "time_s,speed_m_s\n0,0\n");
  EXPECT_EQ(read_truth_csv(path, t, error), Status::kParseError);
  EXPECT_NE(error.find("bad_truth.csv:1: the header has no soc column"), std::string::npos) << error;
  write_text(path, "time_s,soc\n0,0.8\n0.5,abc\n");
  EXPECT_EQ(read_truth_csv(path, t, error), Status::kParseError);
  EXPECT_NE(error.find("bad_truth.csv:3: soc is not a number"), std::string::npos) << error;
  write_text(path, "time_s,soc\n0,0.8\n0,0.8\n");
  EXPECT_EQ(read_truth_csv(path, t, error), Status::kParseError);
  EXPECT_NE(error.find("bad_truth.csv:3: time_s does not increase"), std::string::npos) << error;
  write_text(path, "time_s,soc\n0,1.5\n");
  EXPECT_EQ(read_truth_csv(path, t, error), Status::kParseError);
  EXPECT_NE(error.find("bad_truth.csv:2: soc 1.5 is outside"), std::string::npos) << error;
  write_text(path, "time_s,soc\n0,0.8,1\n");
  EXPECT_EQ(read_truth_csv(path, t, error), Status::kParseError);
  EXPECT_NE(error.find("bad_truth.csv:2: 3 fields"), std::string::npos) << error;
  write_text(path, "time_s,soc\n");
  EXPECT_EQ(read_truth_csv(path, t, error), Status::kParseError);
  // The bundled truth: 2200 rows every 0.5 s, from 0.01 s at SoC 0.85.
  ASSERT_EQ(read_truth_csv(kDataDir + "/logs/dyno_seed1_truth.csv", t, error), Status::kOk) << error;
  EXPECT_EQ(t.time_s.size(), 2200u);
  EXPECT_EQ(t.time_s.front(), 0.01);
  EXPECT_EQ(t.soc.front(), 0.85);
  EXPECT_EQ(t.speed_m_s.size(), 2200u);
}

TEST(ExtractDecode, MissingCorruptAndMalformed) {
  DecodedLog d;
  std::string error;
  EXPECT_EQ(decode_log(temp_path("missing.log"), d, error), Status::kNotFound);
  EXPECT_NE(error.find("missing.log"), std::string::npos) << error;
  // A gzip cut in the middle: an I/O error that names the file and the line reached.
  const std::string whole = read_text(kDataDir + "/logs/dyno_seed1.log.gz");
  const std::string cut = temp_path("cut.log.gz");
  write_text(cut, whole.substr(0, whole.size() / 2));
  EXPECT_EQ(decode_log(cut, d, error), Status::kIoError);
  EXPECT_NE(error.find("cut.log.gz"), std::string::npos) << error;
  EXPECT_NE(error.find("after line"), std::string::npos) << error;
  // Malformed lines are counted and reported as file:line; the rest is read.
  const std::string bad = temp_path("malformed.log");
  write_text(bad,
             "(1700000000.000000) can0 18FF150B#0024FFFFFFFFFFFF\n"
             "this is no candump line\n"
             "(1700000000.100000) can0 18FF150B#0024FFFFFFFFFFFF\n"
             "(1700000000.200000) can0 123#00\n");
  std::vector<std::string> messages;
  ASSERT_EQ(decode_log(bad, d, error, [&](const std::string& m) { messages.push_back(m); }), Status::kOk);
  EXPECT_EQ(d.malformed_lines, 1u);
  EXPECT_EQ(d.skipped_frames, 1u);  // an id the DBC does not have
  EXPECT_EQ(d.speed.size(), 2u);
  EXPECT_NEAR(d.speed[0].speed_m_s, 36.0 / 3.6, 1e-12);  // raw 0x2400 = 9216 / 256 km/h
  EXPECT_TRUE(std::isnan(d.speed[0].motor_current_A));   // never sent
  ASSERT_EQ(messages.size(), 1u);
  EXPECT_NE(messages[0].find("malformed.log:2:"), std::string::npos) << messages[0];
}

}  // namespace
