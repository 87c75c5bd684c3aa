// Power cycle: key-off stores the SoC (NvStorage), the pack rests, key-on restores it
// and corrects it from OCV. And the record's format: versioned, CRC-checked.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "firmware/estimator/estimator.hpp"
#include "hal/nv_storage.hpp"
#include "tests/unit/firmware/estimator/synthetic.hpp"

namespace busrange::estimator {
namespace {

using test::BusState;
using test::Driver;
using test::pack_ocv;
using test::record_for;

TEST(NvRecord, RoundTripsAndRejectsCorruption) {
  PersistentState s;
  s.soc = 0.654321;
  s.capacity_As = 2.9e6;
  s.charge_since_anchor_uAs = -123456789;
  s.anchor_soc = 0.9;
  s.saved_at_us = 1700000000000000;
  std::array<std::uint8_t, kNvRecordSize> buf{};
  ASSERT_EQ(encode_nv_record(s, buf).value_or(0), kNvRecordSize);
  const auto r = decode_nv_record(Span<const std::uint8_t>(buf.data(), buf.size()));
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r.value().soc, s.soc, 1e-9);
  EXPECT_NEAR(r.value().capacity_As, s.capacity_As, 1e-6);
  EXPECT_EQ(r.value().charge_since_anchor_uAs, s.charge_since_anchor_uAs);
  EXPECT_NEAR(r.value().anchor_soc, 0.9, 1e-9);
  EXPECT_EQ(r.value().saved_at_us, s.saved_at_us);
  for (std::size_t i = 0; i < kNvRecordSize; ++i) {  // any flipped bit is caught
    auto bad = buf;
    bad[i] ^= 0x10;
    EXPECT_EQ(decode_nv_record(Span<const std::uint8_t>(bad.data(), bad.size())).status(), Status::kParseError) << i;
  }
  EXPECT_EQ(decode_nv_record(Span<const std::uint8_t>(buf.data(), 10)).status(), Status::kParseError);
  std::array<std::uint8_t, 8> small{};
  EXPECT_EQ(encode_nv_record(s, small).status(), Status::kBufferTooSmall);
  // CRC-32 check value ("123456789" -> 0xCBF43926).
  const std::uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc32(check, 9), 0xCBF43926u);
}

// The float ECU's conversion into the record's units, in integers: exactly v x per_unit
// rounded half away from zero. The reference is long double: a float's 24-bit mantissa times a
// scale below 2^40 fits its 64-bit mantissa, so the product is exact there.
std::int64_t exact_fixed(float v, std::uint64_t per_unit) {
  const long double x = static_cast<long double>(v) * static_cast<long double>(per_unit);
  return static_cast<std::int64_t>(x < 0 ? x - 0.5L : x + 0.5L);
}

TEST(NvRecord, FloatValuesGoIntoTheRecordsUnitsExactly) {
  std::uint32_t seed = 12345u;
  const auto next = [&seed]() { return seed = seed * 1664525u + 1013904223u; };
  for (const std::uint64_t unit : {1'000'000ull, 1'000'000'000ull, 1'000'000'000'000ull}) {
    for (int i = 0; i < 200000; ++i) {
      // Values of the record's fields: SoC and sigmas in [0, 1], capacities up to 2^22 A s, signed.
      const float v = static_cast<float>(next() % 4194304u) / static_cast<float>(1u << (next() % 24u)) *
                      ((next() & 1u) != 0 ? -1.0f : 1.0f);
      ASSERT_EQ(nv_fixed<float>(v, unit), exact_fixed(v, unit)) << v << " x " << unit;
    }
    // Exact halves round away from zero; tiny values and subnormals round to 0.
    EXPECT_EQ(nv_fixed<float>(0.5f, 1u), 1);
    EXPECT_EQ(nv_fixed<float>(-0.5f, 1u), -1);
    EXPECT_EQ(nv_fixed<float>(1e-30f, unit), 0);
    EXPECT_EQ(nv_fixed<float>(1e-45f, unit), 0);
  }
  EXPECT_EQ(nv_fixed<float>(0.654321f, 1'000'000'000u), exact_fixed(0.654321f, 1'000'000'000u));
  EXPECT_EQ(nv_fixed<float>(std::nanf(""), 1'000'000'000u), 0);
  EXPECT_EQ(nv_fixed<float>(INFINITY, 1'000'000'000u), INT64_MAX);
  EXPECT_EQ(nv_fixed<float>(1e30f, 1'000'000'000u), INT64_MAX);
  // double: the host reference's own arithmetic, as before.
  EXPECT_EQ(nv_fixed<double>(0.654321, 1'000'000'000u), 654321000);
  EXPECT_EQ(nv_value<float>(654321000, 1'000'000'000u), 654321000.0f / 1e9f);
}

// The range checks are on the record's integers (no double on the ECU): each field's first
// value out of range is refused, its last one in range taken.
TEST(NvRecord, TheRangeChecksAreOnTheIntegers) {
  const auto decodes = [](const NvFields& f) {
    std::array<std::uint8_t, kNvRecordSize> buf{};
    EXPECT_TRUE(encode_nv_record(f, buf).ok());
    return decode_nv_fields(Span<const std::uint8_t>(buf.data(), buf.size())).ok();
  };
  NvFields f;
  f.soc_e9 = 500'000'000;
  f.capacity_uAs = 1;
  ASSERT_TRUE(decodes(f));
  const auto check = [&](std::int64_t NvFields::*field, std::int64_t last_ok, std::int64_t first_bad) {
    NvFields g = f;
    g.*field = last_ok;
    EXPECT_TRUE(decodes(g)) << last_ok;
    g.*field = first_bad;
    EXPECT_FALSE(decodes(g)) << first_bad;
  };
  check(&NvFields::soc_e9, 1'000'000'000, 1'000'000'001);
  check(&NvFields::soc_e9, 0, -1);
  check(&NvFields::capacity_uAs, 1, 0);
  check(&NvFields::anchor_soc_e9, 1'000'000'000, 1'000'000'001);
  check(&NvFields::capacity_variance_e12, 999'999'999'999, 1'000'000'000'000);
  check(&NvFields::capacity_variance_e12, 0, -1);
  check(&NvFields::anchor_sigma_e9, 999'999'999, 1'000'000'000);
  check(&NvFields::soc_sigma_e9, 1'000'000'000, 1'000'000'001);
  check(&NvFields::soc_drift_uAs, 0, -1);
  check(&NvFields::capacity_drift_uAs, 0, -1);
}

// The float estimator (the ECU's) saves and restores through the integers: the same state
// comes back to within a float's rounding, and saving it again gives the same record.
TEST(NvRecord, TheFloatEstimatorRestoresWhatItSaved) {
  const auto rec = record_for(0.654321, kXcelsiorCharge40.capacity_As());
  Estimator<float> a(kXcelsiorCharge40, EstimatorConfig{});
  ASSERT_EQ(a.restore(Span<const std::uint8_t>(rec.data(), rec.size()), 0.0f), Status::kOk);
  const NvFields first = a.nv_fields(7);
  EXPECT_NEAR(static_cast<double>(first.soc_e9) * 1e-9, 0.654321, 1e-7);
  EXPECT_NEAR(static_cast<double>(first.capacity_uAs) * 1e-6, kXcelsiorCharge40.capacity_As(),
              1e-7 * kXcelsiorCharge40.capacity_As());
  EXPECT_EQ(first.saved_at_us, 7);
  std::array<std::uint8_t, kNvRecordSize> buf{};
  ASSERT_TRUE(encode_nv_record(first, buf).ok());
  Estimator<float> b(kXcelsiorCharge40, EstimatorConfig{});
  ASSERT_EQ(b.restore(Span<const std::uint8_t>(buf.data(), buf.size()), 0.0f), Status::kOk);
  const NvFields second = b.nv_fields(7);
  EXPECT_EQ(second.soc_e9, first.soc_e9);
  EXPECT_EQ(second.capacity_uAs, first.capacity_uAs);
  EXPECT_EQ(second.soc_sigma_e9, first.soc_sigma_e9);
  EXPECT_EQ(second.capacity_variance_e12, first.capacity_variance_e12);
}

std::array<std::uint8_t, kNvRecordSize> key_off(const Estimator<double>& est, hal::NvStorage& nv) {
  std::array<std::uint8_t, kNvRecordSize> buf{};
  EXPECT_TRUE(encode_nv_record(est.persistent_state(0), buf).ok());
  EXPECT_EQ(nv.write(Span<const std::uint8_t>(buf.data(), buf.size())), Status::kOk);
  return buf;
}

Status key_on(Estimator<double>& est, hal::NvStorage& nv, double off_s) {
  std::array<std::uint8_t, kNvStorageSize> buf{};
  std::size_t n = 0;
  const Status s = nv.read(Span<std::uint8_t>(buf.data(), buf.size()), n);
  if (s != Status::kOk) return s;
  return est.restore(Span<const std::uint8_t>(buf.data(), n), off_s);
}

TEST(PowerCycle, RestoresTheStoredSocAndCorrectsItByOcvAfterARest) {
  hal::MemoryNvStorage<estimator::kNvStorageSize> nv;
  const EstimatorConfig c;
  Driver<double> drv(c);
  BusState bus;
  {
    Estimator<double> day(kXcelsiorCharge40, c);
    const auto rec = record_for(0.70);
    ASSERT_EQ(day.restore(Span<const std::uint8_t>(rec.data(), rec.size()), 0.0), Status::kOk);
    bus[Signal::kBatteryCurrent] = 300.0;
    bus[Signal::kBatteryVoltage] = 560.0;
    const double soc = drv.run(day, bus, 600.0).soc;
    EXPECT_NEAR(soc, 0.70 - 180000.0 / kXcelsiorCharge40.capacity_As(), 1e-9);
    key_off(day, nv);
  }
  // Overnight the pack settles at an OCV that says 0.62 (the count drifted by 2 pp). On the
  // steep middle of the curve the pack meter's OCV (sigma 0.5 pp) outweighs a count aged by
  // a day's capacity error and a night off (sigma ~1 pp): most of the 2 pp are corrected.
  bus[Signal::kBatteryCurrent] = 12.0;  // aux already on at key-on
  bus[Signal::kBatteryVoltage] = pack_ocv(0.62) - 12.0 * 1.5e-3;
  bus[Signal::kPackVoltage] = bus[Signal::kBatteryVoltage];
  const double counted = 0.70 - 180000.0 / kXcelsiorCharge40.capacity_As();
  {
    Estimator<double> morning(kXcelsiorCharge40, c);
    ASSERT_EQ(key_on(morning, nv, 8 * 3600.0), Status::kOk);
    const double soc = Driver<double>(c).run(morning, bus, 0.01).soc;
    EXPECT_LT(std::abs(soc - 0.62), 0.3 * (counted - 0.62)) << soc;
  }
  // A short stop (2 min off) keeps the stored SoC: the pack has not rested.
  {
    Estimator<double> quick(kXcelsiorCharge40, c);
    ASSERT_EQ(key_on(quick, nv, 120.0), Status::kOk);
    EXPECT_NEAR(Driver<double>(c).run(quick, bus, 0.01).soc, counted, 1e-6);
  }
}

TEST(PowerCycle, ACorruptRecordIsFlaggedAndTheVoltageUsed) {
  hal::MemoryNvStorage<estimator::kNvStorageSize> nv;
  std::array<std::uint8_t, kNvRecordSize> junk{};
  ASSERT_EQ(nv.write(Span<const std::uint8_t>(junk.data(), junk.size())), Status::kOk);
  Estimator<double> est(kXcelsiorCharge40, EstimatorConfig{});
  EXPECT_EQ(key_on(est, nv, 0.0), Status::kParseError);
  BusState bus;
  bus[Signal::kBatteryVoltage] = pack_ocv(0.55);
  const auto out = Driver<double>().run(est, bus, 0.01);
  EXPECT_NEAR(out.soc, 0.55, 1e-6);
  EXPECT_NE(out.faults & kFaultNvInvalid, 0u);
}

}  // namespace
}  // namespace busrange::estimator
