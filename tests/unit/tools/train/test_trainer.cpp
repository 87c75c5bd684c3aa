// The trainer: bit-for-bit determinism for a seed, learning a known smooth function to a
// stated RMSE, the physics penalty's effect, progress output, the data split.
#include "tools/train/trainer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "tools/train/dataset.hpp"
#include "tools/train/synthetic.hpp"

namespace busrange::train {
namespace {

double rms(const Dataset& d) {
  double s = 0.0;
  for (double y : d.y) s += y * y;
  return std::sqrt(s / static_cast<double>(d.y.size()));
}

std::uint64_t fnv(const std::vector<double>& v, std::uint64_t h = 0xcbf29ce484222325ULL) {
  for (double x : v) {
    unsigned char b[8];
    std::memcpy(b, &x, 8);
    for (unsigned char c : b) h = (h ^ c) * 0x100000001b3ULL;
  }
  return h;
}

// Every source of randomness on: initialisation, shuffle, dropout; and batch norm and
// the penalty, whose arithmetic must be as repeatable.
TrainConfig busy_config() {
  TrainConfig c = compact_regen_config();
  c.network.hidden = {{12, true, 0.0}, {10, false, 0.2}};
  c.epochs = 4;
  c.batch_size = 8;
  c.penalty.weight = 0.5;
  c.progress = nullptr;
  return c;
}

TEST(Trainer, SameSeedGivesTheSameWeightsBitForBit) {
  const DatasetSplit split = split_dataset(synthetic_regen_dataset(600, 3), 1);
  const TrainConfig c = busy_config();
  const TrainResult a = train(split.train, split.test, c);
  const TrainResult b = train(split.train, split.test, c);
  ASSERT_EQ(a.network.parameters().size(), b.network.parameters().size());
  EXPECT_EQ(0, std::memcmp(a.network.parameters().data(), b.network.parameters().data(),
                           a.network.parameters().size() * sizeof(double)));
  EXPECT_EQ(fnv(a.network.batch_norm_mean(0)), fnv(b.network.batch_norm_mean(0)));
  EXPECT_EQ(fnv(a.network.batch_norm_var(0)), fnv(b.network.batch_norm_var(0)));
  ASSERT_EQ(a.history.size(), 4u);
  for (std::size_t e = 0; e < a.history.size(); ++e) {
    EXPECT_EQ(0, std::memcmp(&a.history[e].loss, &b.history[e].loss, sizeof(double)));
    EXPECT_EQ(0, std::memcmp(&a.history[e].test_rmse, &b.history[e].test_rmse, sizeof(double)));
  }
  // Another seed, other weights.
  TrainConfig other = c;
  other.seed = 2;
  const TrainResult d = train(split.train, split.test, other);
  EXPECT_NE(fnv(a.network.parameters()), fnv(d.network.parameters()));
}

// The weights of this run, hashed. PCG32, Irwin-Hall normals, + - * / and sqrt only,
// -ffp-contract=off: any conforming compiler and standard library give these bits. A
// change to the trainer's arithmetic or its order of random draws changes the hash on
// purpose: update it then, and say so in the commit.
TEST(Trainer, WeightsHashIsStable) {
  const DatasetSplit split = split_dataset(synthetic_regen_dataset(600, 3), 1);
  const TrainResult a = train(split.train, split.test, busy_config());
  std::printf("weights hash 0x%016llx\n", static_cast<unsigned long long>(fnv(a.network.parameters())));
  EXPECT_EQ(fnv(a.network.parameters()), 0xb60c6e336d8a8f1bULL);
}

// The compact default learns the synthetic regen map (synthetic.hpp; rms(P_EM) 68.9 kW
// on this test set) to 713.9 W RMSE (1.04 %) in 40 epochs; asserted: below 1.5 %.
TEST(Trainer, LearnsTheSyntheticRegenMap) {
  const DatasetSplit split = split_dataset(synthetic_regen_dataset(3000, 1), 1);
  TrainConfig c = compact_regen_config();
  c.progress = nullptr;
  const TrainResult r = train(split.train, split.test, c);
  const double rel = r.test_rmse / rms(split.test);
  std::printf("test RMSE %.1f W = %.3f %% of rms(y) %.1f W\n", r.test_rmse, 100.0 * rel, rms(split.test));
  EXPECT_LT(rel, 0.015);
  EXPECT_DOUBLE_EQ(r.test_rmse, rmse(r, split.test));
  // Learning happened: the first epoch was far worse.
  EXPECT_GT(r.history.front().test_rmse, 3.0 * r.test_rmse);
}

TEST(Trainer, PrintsOneProgressLinePerEpoch) {
  const DatasetSplit split = split_dataset(synthetic_regen_dataset(200, 1), 1);
  TrainConfig c = compact_regen_config();
  c.epochs = 3;
  std::ostringstream out;
  c.progress = &out;
  const TrainResult r = train(split.train, split.test, c);
  std::istringstream lines(out.str());
  std::string line;
  int n = 0;
  while (std::getline(lines, line)) {
    ++n;
    EXPECT_EQ(line.rfind("epoch " + std::to_string(n) + "/3  loss ", 0), 0u) << line;
    EXPECT_NE(line.find("  test RMSE "), std::string::npos) << line;
  }
  EXPECT_EQ(n, 3);
  c.progress = nullptr;  // silent: nothing on stderr
  ::testing::internal::CaptureStderr();
  const TrainResult quiet = train(split.train, split.test, c);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  EXPECT_EQ(r.test_rmse, quiet.test_rmse);
}

// With noise on the output (3 kW), an unconstrained fit predicts regen power of the wrong
// sign at small torques and more power than the shaft gives; the penalty (weight 10)
// reduces the summed violation on the test set from 8001 W to 3654 W (asserted: < 0.7 x)
// at about the same RMSE.
TEST(Trainer, PhysicsPenaltyReducesViolations) {
  const DatasetSplit split = split_dataset(synthetic_regen_dataset(1500, 5, 3000.0), 1);
  auto violations = [&](const TrainResult& r) {
    double sum = 0.0;
    for (std::size_t k = 0; k < split.test.size(); ++k) {
      double y = 0.0;
      r.predict(split.test.input(k), &y);
      const double mech = split.test.input(k)[0] * split.test.input(k)[1];
      if (y > 0.0) sum += y;
      if (y < mech) sum += mech - y;
    }
    return sum;
  };
  TrainConfig c = compact_regen_config();
  c.progress = nullptr;
  const TrainResult plain = train(split.train, split.test, c);
  c.penalty.weight = 10.0;
  const TrainResult penalised = train(split.train, split.test, c);
  std::printf("violations: plain %.0f W, penalised %.0f W (sum over %zu samples)\n", violations(plain),
              violations(penalised), split.test.size());
  EXPECT_LT(violations(penalised), 0.7 * violations(plain));
  EXPECT_LT(penalised.test_rmse, 1.5 * plain.test_rmse);
}

TEST(Trainer, RejectsDataThatDoNotFit) {
  const Dataset d = synthetic_regen_dataset(20, 1);
  TrainConfig c = compact_regen_config();
  c.progress = nullptr;
  c.network.inputs = 4;
  EXPECT_THROW(train(d, Dataset(), c), std::invalid_argument);  // the training set alone
  Dataset wide_test(4, 1);  // and the test set alone
  const double x4[4] = {0, 0, 0, 0}, y1 = 0;
  wide_test.add(x4, &y1);
  c = compact_regen_config();
  c.progress = nullptr;
  EXPECT_THROW(train(d, wide_test, c), std::invalid_argument);
  c = compact_regen_config();
  c.penalty.weight = 1.0;
  c.penalty.torque_input = 7;
  EXPECT_THROW(train(d, d, c), std::invalid_argument);
}

TEST(Dataset, SplitIsTheThesisTenSections) {
  const Dataset d = synthetic_regen_dataset(1000, 1);
  const DatasetSplit s = split_dataset(d, 4);
  EXPECT_EQ(s.train.size(), 800u);
  EXPECT_EQ(s.test.size(), 200u);
  EXPECT_EQ(dataset_hash(split_dataset(d, 4).test), dataset_hash(s.test));
  EXPECT_NE(dataset_hash(split_dataset(d, 5).test), dataset_hash(s.test));
  EXPECT_NE(dataset_hash(s.train), dataset_hash(d));
}

TEST(Dataset, HashCoversSizesAndBits) {
  Dataset a(1, 1), b(1, 1);
  const double x = 1.0, y = 2.0, y2 = std::nextafter(2.0, 3.0);
  a.add(&x, &y);
  b.add(&x, &y2);
  EXPECT_NE(dataset_hash(a), dataset_hash(b));
  Dataset c(2, 0);
  const double xx[2] = {1.0, 2.0};
  c.add(xx, nullptr);
  EXPECT_NE(dataset_hash(a), dataset_hash(c));
}

TEST(Synthetic, MapIsRegenLikeAndPhysical) {
  const Dataset d = synthetic_regen_dataset(2000, 1);
  for (std::size_t k = 0; k < d.size(); ++k) {
    const double t = d.input(k)[0], w = d.input(k)[1];
    EXPECT_LT(t, 0.0);
    EXPECT_LE(-t * w, 160000.0 * (1 + 1e-12));
    EXPECT_LT(d.output(k)[0], 0.0);
    EXPECT_GT(d.output(k)[0], t * w);  // |P_EM| < |T omega|
  }
}

}  // namespace
}  // namespace busrange::train
