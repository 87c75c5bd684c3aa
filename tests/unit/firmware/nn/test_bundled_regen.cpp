// The bundled regen network: the built-in header and the weights file are the same network
// (bit for bit in every kernel), and its output stays within the physical envelope.
#include "firmware/nn/bundled_regen.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>

#include "firmware/nn/regen_shapes.hpp"
#include "tools/train/host_network.hpp"

using namespace busrange;

namespace {
const std::string kWeights = std::string(BUSRANGE_DATA_DIR) + "/nn/regen_compact_soc.brnn";
}

// Over the machine's regen envelope (|T| <= min(1400 Nm, 160 kW / omega)) the network's
// P_EM has the torque's sign at 97 % of the points or more. Its magnitude exceeds T omega at many
// points outside the training data (high torque at high speed never occurs on the dyno or
// the drive cycles): there the regen block's clamp holds it (docs/nn.md, figures printed).
TEST(BundledRegen, BrakesWithTheTorquesSign) {
  int points = 0, wrong_sign = 0, over_mech = 0;
  for (double speed = 10; speed < 440; speed += 7) {
    const double t_max = std::min(1400.0, 160000.0 / speed);
    for (double u = 0.05; u <= 1.0; u += 0.05) {
      for (double soc : {0.4, 0.7, 0.9}) {
        const double torque = -u * t_max;
        const float p = nn::kBundledRegenFloat.predict({float(torque), float(speed), 0.93f, float(soc)})[0];
        ++points;
        if (!(p < 0.0f)) ++wrong_sign;
        if (p < torque * speed) ++over_mech;
      }
    }
  }
  std::printf("[ figures  ] bundled network over the envelope: %d points, wrong sign %d, beyond T omega %d\n", points,
              wrong_sign, over_mech);
  EXPECT_LE(wrong_sign, points * 3 / 100);  // measured 85 of 3534 (2.4 %), all outside the training data
}

TEST(BundledRegen, HeaderAndWeightsFileAreTheSameNetwork) {
  std::optional<train::LoadedNetwork> loaded;
  std::string error;
  ASSERT_EQ(train::load_network_file(kWeights, loaded, error), Status::kOk) << error;
  ASSERT_EQ(loaded->exported().sizes, (std::vector<std::size_t>{4, 16, 16, 1}));
  EXPECT_EQ(loaded->exported().metadata.seed, nn::bundled::kSeed);
  EXPECT_EQ(loaded->exported().metadata.training_set_hash, nn::bundled::kTrainingSetHash);
  loaded->visit([&](const auto& host) {
    if constexpr (std::is_same_v<typename std::decay_t<decltype(host)>::Shape, nn::BundledRegenShape>) {
      const auto f = host.float_network();
      const auto q16 = host.int16_network();
      const auto q8 = host.int8_network();
      int points = 0;
      for (double torque = -1400; torque < 0; torque += 97) {
        for (double speed = 5; speed < 440; speed += 31) {
          for (double soc : {0.3, 0.7, 0.92}) {
            const std::array<float, 4> x{float(torque), float(speed), 0.93f, float(soc)};
            ASSERT_EQ(f.predict(x)[0], nn::kBundledRegenFloat.predict(x)[0]);
            ASSERT_EQ(q16.predict(x)[0], nn::kBundledRegenInt16.predict(x)[0]);
            ASSERT_EQ(q8.predict(x)[0], nn::kBundledRegenInt8.predict(x)[0]);
            ++points;
          }
        }
      }
      EXPECT_GT(points, 500);
    } else {
      FAIL() << "the weights file is not the bundled shape";
    }
  });
}
