// The thesis's Figure 15 check on the generated header: the firmware's networks (float,
// int16, int8), compiled from the header busrange-train wrote at build time, against the
// trainer's double network on the synthetic test set (its outputs in the reference CSV);
// and the weights file of the same run, loaded at run time, against the header, bit for
// bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "nn/regen_synthetic.hpp"
#include "tests/unit/firmware/nn/generated_network.hpp"
#include "tools/train/host_network.hpp"

namespace busrange::nn {
namespace {

namespace gen = generated::regen_synthetic;

struct Reference {
  std::vector<std::array<float, 3>> x;
  std::vector<double> y;  // the trainer's double network
  double rms = 0.0;
};

Reference load_reference() {
  Reference r;
  std::ifstream f(BUSRANGE_NN_TEST_DIR "/regen_synthetic_reference.csv");
  std::string line;
  std::getline(f, line);  // x0,x1,x2,target0,model0
  double ss = 0.0;
  while (std::getline(f, line)) {
    double v[5];
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3], &v[4]) != 5) continue;
    r.x.push_back({static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])});
    r.y.push_back(v[4]);
    ss += v[4] * v[4];
  }
  r.rms = r.y.empty() ? 0.0 : std::sqrt(ss / static_cast<double>(r.y.size()));
  return r;
}

// Measured on the 600 test samples: float 1.76e-6 (of max(|y|, rms y)), int16 6.73e-4
// and int8 8.56e-3 (of rms y); the bounds 1e-5, 1e-3 and 2e-2, asserted tighter.
TEST(GeneratedHeader, MatchesTheTrainersDoubleNetwork) {
  const Reference ref = load_reference();
  ASSERT_EQ(ref.x.size(), 600u);
  double worst_f = 0.0, worst_16 = 0.0, worst_8 = 0.0;
  std::uint32_t sat16 = 0, sat8 = 0;
  for (std::size_t k = 0; k < ref.x.size(); ++k) {
    const double y = ref.y[k];
    const double scale = std::fabs(y) > ref.rms ? std::fabs(y) : ref.rms;
    worst_f = std::max(worst_f, std::fabs(double(test::generated_float(ref.x[k])) - y) / scale);
    worst_16 = std::max(worst_16, std::fabs(double(test::generated_int16(ref.x[k], sat16)) - y) / ref.rms);
    worst_8 = std::max(worst_8, std::fabs(double(test::generated_int8(ref.x[k], sat8)) - y) / ref.rms);
  }
  std::printf("generated header vs trainer: float %.2e, int16 %.2e, int8 %.2e; rms(y) %.1f; saturations %u, %u\n",
              worst_f, worst_16, worst_8, ref.rms, sat16, sat8);
  EXPECT_LE(worst_f, 5e-6);
  EXPECT_LE(worst_16, 1e-3);
  EXPECT_LE(worst_8, 1.5e-2);
  EXPECT_EQ(sat16, 0u);
  EXPECT_EQ(sat8, 0u);
}

template <typename T>
bool same_bits(const T* a, const std::vector<T>& b) {
  return std::memcmp(a, b.data(), b.size() * sizeof(T)) == 0;
}

TEST(GeneratedHeader, WeightsFileOfTheSameRunGivesTheSameNetwork) {
  std::optional<train::LoadedNetwork> loaded;
  std::string error;
  ASSERT_EQ(train::load_network_file(BUSRANGE_NN_TEST_DIR "/regen_synthetic.brnn", loaded, error), Status::kOk) << error;
  const train::ExportedNetwork& e = loaded->exported();
  EXPECT_EQ(e.metadata.training_set_hash, gen::kTrainingSetHash);
  EXPECT_EQ(e.metadata.seed, gen::kSeed);
  EXPECT_EQ(e.metadata.training_samples, gen::kTrainingSamples);
  EXPECT_EQ(e.metadata.test_rmse, gen::kTestRmse);
  loaded->visit([&](const auto& host) {
    using S = typename std::decay_t<decltype(host.float_network())>::NetShape;
    if constexpr (std::is_same_v<S, gen::NetShape>) {
      const auto f = host.float_network();
      const auto q16 = host.int16_network();
      const auto q8 = host.int8_network();
      for (std::size_t l = 0; l < S::kLayers; ++l) {
        // The header's float arrays are the file's doubles rounded to float.
        for (std::size_t k = 0; k < S::inputs_of(l) * S::outputs_of(l); ++k) {
          ASSERT_EQ(gen::kFloat.weights[l][k], f.params().weights[l][k]) << l << " " << k;
        }
        EXPECT_TRUE(same_bits(gen::kInt8.weights[l], e.int8.weights[l])) << l;
        EXPECT_TRUE(same_bits(gen::kInt16.weights[l], e.int16.weights[l])) << l;
        EXPECT_TRUE(same_bits(gen::kInt8.biases[l], e.int8.biases[l])) << l;
        EXPECT_TRUE(same_bits(gen::kInt16.biases[l], e.int16.biases[l])) << l;
      }
      const Reference ref = load_reference();
      std::uint32_t sat = 0;
      for (const auto& x : ref.x) {
        EXPECT_EQ(f.predict(x)[0], test::generated_float(x));
        EXPECT_EQ(q16.predict(x)[0], test::generated_int16(x, sat));
        EXPECT_EQ(q8.predict(x)[0], test::generated_int8(x, sat));
      }
    } else {
      ADD_FAILURE() << "the weights file loaded as another size";
    }
  });
}

}  // namespace
}  // namespace busrange::nn
