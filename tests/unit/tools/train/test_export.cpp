// The exporter and the weights file: the quantisation rule's multipliers, the file's
// round trip and every rejection, the host's two network sizes, and the parity of the
// firmware kernels (float, int16, int8) with the trainer's double network (Figure 15)
// at the compact and the thesis size.
#include "tools/train/export.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "firmware/nn/regen_shapes.hpp"
#include "tools/train/host_network.hpp"
#include "tools/train/synthetic.hpp"
#include "tools/train/weights_file.hpp"

namespace busrange::train {
namespace {

TEST(ToMultiplier, FollowsTheRule) {
  nn::Multiplier m = to_multiplier(0.375);  // 0.375 = 49152 / 2^17
  EXPECT_EQ(m.multiplier, 49152);
  EXPECT_EQ(m.shift, 17);
  m = to_multiplier(1.0);
  EXPECT_EQ(m.multiplier, 32768);
  EXPECT_EQ(m.shift, 15);
  m = to_multiplier(std::ldexp(1.0, -47));  // the smallest factor kept
  EXPECT_EQ(m.multiplier, 32768);
  EXPECT_EQ(m.shift, 62);
  m = to_multiplier(std::ldexp(1.0, -48));
  EXPECT_EQ(m.multiplier, 0);
  EXPECT_TRUE(nn::valid(m));
  m = to_multiplier(0.0);
  EXPECT_EQ(m.multiplier, 0);
  // Rounding up to 2^16 renormalises: (2^16 - 0.25) / 2^16 -> 32768 / 2^15.
  m = to_multiplier((65536.0 - 0.25) / 65536.0);
  EXPECT_EQ(m.multiplier, 32768);
  EXPECT_EQ(m.shift, 15);
  EXPECT_THROW(to_multiplier(32768.0), std::runtime_error);
  EXPECT_THROW(to_multiplier(-1.0), std::runtime_error);
  EXPECT_TRUE(nn::valid(to_multiplier(32767.0)));
  // Relative error at most 2^-16 over many magnitudes.
  for (double f = 1e-12; f < 3e4; f *= 1.37) {
    const nn::Multiplier q = to_multiplier(f);
    ASSERT_TRUE(nn::valid(q)) << f;
    const double back = std::ldexp(static_cast<double>(q.multiplier), -q.shift);
    EXPECT_LE(std::fabs(back - f), f * std::ldexp(1.0, -16)) << f;
  }
}

struct Trained {
  DatasetSplit split;
  TrainResult result;
  ExportedNetwork net;
  ExportReport report;
};

Trained train_compact() {
  DatasetSplit split = split_dataset(synthetic_regen_dataset(3000, 1), 1);
  TrainConfig c = compact_regen_config();
  c.progress = nullptr;
  TrainResult r = train(split.train, split.test, c);
  ExportReport rep;
  ExportedNetwork e = export_network(r, split.train, &rep);
  return {std::move(split), std::move(r), std::move(e), rep};
}

// Thesis size with batch norm and dropout, trained briefly: 3 epochs on 640 samples at
// minibatch 16 (0.8 s). A barely trained one (2 epochs at minibatch 4) is near random and
// the worst case for int8: 2.4e-2 (docs/nn.md).
Trained train_thesis() {
  DatasetSplit split = split_dataset(synthetic_regen_dataset(800, 2), 1);
  TrainConfig c = thesis_regen_config();
  c.epochs = 3;
  c.batch_size = 16;
  c.progress = nullptr;
  TrainResult r = train(split.train, split.test, c);
  ExportReport rep;
  ExportedNetwork e = export_network(r, split.train, &rep);
  return {std::move(split), std::move(r), std::move(e), rep};
}

// For the file tests, where the fit does not matter: 300 samples, 1 epoch (ctest runs
// every test in its own process, so each one trains what it uses).
Trained train_quick(TrainConfig c) {
  DatasetSplit split = split_dataset(synthetic_regen_dataset(300, 3), 1);
  c.epochs = 1;
  c.progress = nullptr;
  TrainResult r = train(split.train, split.test, c);
  ExportReport rep;
  ExportedNetwork e = export_network(r, split.train, &rep);
  return {std::move(split), std::move(r), std::move(e), rep};
}

const Trained& compact() {
  static const Trained t = train_compact();
  return t;
}
const Trained& thesis() {
  static const Trained t = train_thesis();
  return t;
}
const Trained& compact_quick() {
  static const Trained t = train_quick(compact_regen_config());
  return t;
}
const Trained& thesis_quick() {
  static const Trained t = train_quick(thesis_regen_config());
  return t;
}

struct Parity {
  double float_rel = 0.0;  // max |diff| / max(|y|, rms(y))
  double int16_rel = 0.0;  // max |diff| / rms(y)
  double int8_rel = 0.0;
  double double_rel = 0.0;
  std::uint32_t int16_saturations = 0, int8_saturations = 0;
};

template <typename S>
Parity parity(const Trained& t) {
  const HostNetwork<S> host(t.net);
  const auto dbl = host.double_network();
  const auto flt = host.float_network();
  const auto q16 = host.int16_network();
  const auto q8 = host.int8_network();
  const Dataset& test = t.split.test;
  std::vector<double> ref(test.size());
  for (std::size_t k = 0; k < test.size(); ++k) t.result.predict(test.input(k), &ref[k]);
  double ss = 0.0;
  for (double y : ref) ss += y * y;
  const double rms_y = std::sqrt(ss / static_cast<double>(ref.size()));
  Parity p;
  for (std::size_t k = 0; k < test.size(); ++k) {
    std::array<double, S::kInputs> xd{};
    std::array<float, S::kInputs> xf{};
    for (std::size_t i = 0; i < S::kInputs; ++i) {
      xd[i] = test.input(k)[i];
      xf[i] = static_cast<float>(test.input(k)[i]);
    }
    const double y = ref[k];
    const double scale = std::fabs(y) > rms_y ? std::fabs(y) : rms_y;
    p.double_rel = std::max(p.double_rel, std::fabs(dbl.predict(xd)[0] - y) / scale);
    p.float_rel = std::max(p.float_rel, std::fabs(static_cast<double>(flt.predict(xf)[0]) - y) / scale);
    p.int16_rel = std::max(p.int16_rel, std::fabs(static_cast<double>(q16.predict(xf, p.int16_saturations)[0]) - y) / rms_y);
    p.int8_rel = std::max(p.int8_rel, std::fabs(static_cast<double>(q8.predict(xf, p.int8_saturations)[0]) - y) / rms_y);
  }
  return p;
}

void print(const char* name, const Parity& p) {
  std::printf("%s parity: double %.2e, float %.2e (of max(|y|, rms y)); int16 %.2e, int8 %.2e (of rms y); "
              "saturations int16 %u, int8 %u\n",
              name, p.double_rel, p.float_rel, p.int16_rel, p.int8_rel, p.int16_saturations, p.int8_saturations);
}

// Figure 15's check on the synthetic test set (600 samples), the bounds
// float <= 1e-5 x max(|y|, rms y), int16 <= 1e-3 x rms y, int8 <= 2e-2 x rms y.
// Measured: float 1.76e-6, int16 6.73e-4, int8 8.56e-3; asserted tighter where the
// margin allows (a change to the rule or the exporter that loses precision fails).
TEST(Parity, CompactFirmwareNetworksMatchTheTrainer) {
  const Parity p = parity<nn::RegenCompactShape>(compact());
  print("compact", p);
  EXPECT_LT(p.double_rel, 1e-12);  // batch norm folding and the kernel's sum order only
  EXPECT_LE(p.float_rel, 5e-6);
  EXPECT_LE(p.int16_rel, 1e-3);
  EXPECT_LE(p.int8_rel, 1.5e-2);
  EXPECT_EQ(p.int16_saturations, 0u);
  EXPECT_EQ(p.int8_saturations, 0u);
}

// The thesis size, batch norm folded, on its test set (160 samples). Measured: float
// 5.72e-7, int16 5.32e-4, int8 8.19e-3.
TEST(Parity, ThesisFirmwareNetworksMatchTheTrainer) {
  const Parity p = parity<nn::RegenThesisShape>(thesis());
  print("thesis", p);
  EXPECT_LT(p.double_rel, 1e-12);
  EXPECT_LE(p.float_rel, 5e-6);
  EXPECT_LE(p.int16_rel, 1e-3);
  EXPECT_LE(p.int8_rel, 1.5e-2);
  EXPECT_EQ(p.int16_saturations, 0u);
  EXPECT_EQ(p.int8_saturations, 0u);
}

TEST(Export, QuantisedWeightsUseTheFullRangeAndStayInIt) {
  const ExportedNetwork& e = compact().net;
  for (std::size_t l = 0; l < e.dense_layers(); ++l) {
    int max8 = 0, max16 = 0;
    for (std::int8_t w : e.int8.weights[l]) max8 = std::max(max8, std::abs(static_cast<int>(w)));
    for (std::int16_t w : e.int16.weights[l]) max16 = std::max(max16, std::abs(static_cast<int>(w)));
    EXPECT_EQ(max8, 127) << l;  // the largest weight maps to Qmax
    EXPECT_EQ(max16, 32767) << l;
  }
  EXPECT_EQ(e.int8.requant.size(), 2u);
  EXPECT_EQ(compact().report.int8_bias_saturations, 0u);
  EXPECT_EQ(compact().report.int16_bias_saturations, 0u);
  EXPECT_EQ(e.metadata.training_samples, 2400u);
  EXPECT_EQ(e.metadata.training_set_hash, dataset_hash(compact().split.train));
  EXPECT_EQ(e.metadata.test_rmse, compact().result.test_rmse);
}

TEST(Export, HeaderNamesItsContents) {
  std::ostringstream os;
  write_header(compact().net, "regen_unit", os);
  const std::string h = os.str();
  EXPECT_NE(h.find("namespace busrange::nn::generated::regen_unit {"), std::string::npos);
  EXPECT_NE(h.find("using NetShape = ::busrange::nn::Shape<3, 16, 16, 1>;"), std::string::npos);
  EXPECT_NE(h.find("inline constexpr float kFloatWeights0[48] = {"), std::string::npos);
  EXPECT_NE(h.find("inline constexpr std::int8_t kInt8Weights1[256] = {"), std::string::npos);
  EXPECT_NE(h.find("inline constexpr std::int64_t kInt16Biases2[1] = {"), std::string::npos);
  EXPECT_NE(h.find("::busrange::nn::QuantParams<std::int16_t, NetShape> kInt16{"), std::string::npos);
  EXPECT_NE(h.find("kTestRmse = "), std::string::npos);
  EXPECT_THROW(write_header(compact().net, "not-an-identifier", os), std::invalid_argument);
}

// --- the weights file -------------------------------------------------------------

std::string temp_path(const std::string& name) { return ::testing::TempDir() + "busrange_nn_" + name; }

void write_bytes(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

TEST(WeightsFile, RoundTripsEveryField) {
  const ExportedNetwork& e = compact_quick().net;
  const std::string path = temp_path("compact.brnn");
  std::string error;
  ASSERT_EQ(write_weights_file(e, path, error), Status::kOk) << error;
  ExportedNetwork back;
  ASSERT_EQ(read_weights_file(path, back, error), Status::kOk) << error;
  EXPECT_EQ(back.sizes, e.sizes);
  EXPECT_EQ(back.weights, e.weights);
  EXPECT_EQ(back.biases, e.biases);
  EXPECT_EQ(back.input_offset, e.input_offset);
  EXPECT_EQ(back.input_scale, e.input_scale);
  EXPECT_EQ(back.output_scale, e.output_scale);
  EXPECT_EQ(back.output_offset, e.output_offset);
  EXPECT_EQ(back.leaky_slope, e.leaky_slope);
  EXPECT_EQ(back.int8.weights, e.int8.weights);
  EXPECT_EQ(back.int16.biases, e.int16.biases);
  EXPECT_EQ(back.metadata.training_set_hash, e.metadata.training_set_hash);
  EXPECT_EQ(back.metadata.test_rmse, e.metadata.test_rmse);
  EXPECT_EQ(encode_weights(back), encode_weights(e));  // nothing lost
  // 3-16-16-1: 16-byte header, 4 CRC, payload of sizes, metadata, f64, int8, int16.
  // Per hidden unit (32) 6 bytes of requantisation.
  EXPECT_EQ(encode_weights(e).size(), 16u + 4u + 20u + 40u + 64u + 353u * 8u + (16u + 320u + 33u * 4u + 32u * 6u) +
                                          (16u + 640u + 33u * 8u + 32u * 6u));
}

TEST(WeightsFile, HostLoadsBothSizesAndTheirNetworksMatch) {
  for (const Trained* t : {&compact_quick(), &thesis_quick()}) {
    const std::string path = temp_path(shape_name(t->net.sizes) + ".brnn");
    std::string error;
    ASSERT_EQ(write_weights_file(t->net, path, error), Status::kOk) << error;
    std::optional<LoadedNetwork> loaded;
    ASSERT_EQ(load_network_file(path, loaded, error), Status::kOk) << error;
    ASSERT_TRUE(loaded.has_value());
    EXPECT_EQ(loaded->exported().sizes, t->net.sizes);
    // The loaded networks give the in-memory ones' bits.
    loaded->visit([&](const auto& host) {
      using S = typename std::decay_t<decltype(host.float_network())>::NetShape;
      const HostNetwork<S> mem(t->net);
      std::array<float, S::kInputs> x{};
      for (std::size_t k = 0; k < t->split.test.size(); ++k) {
        for (std::size_t i = 0; i < S::kInputs; ++i) x[i] = static_cast<float>(t->split.test.input(k)[i]);
        EXPECT_EQ(host.float_network().predict(x)[0], mem.float_network().predict(x)[0]);
        EXPECT_EQ(host.int8_network().predict(x)[0], mem.int8_network().predict(x)[0]);
        EXPECT_EQ(host.int16_network().predict(x)[0], mem.int16_network().predict(x)[0]);
      }
    });
  }
}

// Each rejection names the file and what is wrong.
class WeightsFileRejects : public ::testing::Test {
 protected:
  void SetUp() override { good_ = encode_weights(compact_quick().net); }
  Status load(const std::vector<std::uint8_t>& bytes, const char* name) {
    path_ = temp_path(name);
    write_bytes(path_, bytes);
    std::optional<LoadedNetwork> out;
    error_.clear();
    const Status s = load_network_file(path_, out, error_);
    EXPECT_EQ(out.has_value(), s == Status::kOk);
    EXPECT_EQ(error_.rfind(path_ + ": ", 0), 0u) << error_;
    return s;
  }
  // Recomputes the CRC after a deliberate edit, so the check behind it is reached.
  static void fix_crc(std::vector<std::uint8_t>& b) {
    const std::uint32_t c = crc32(b.data(), b.size() - 4);
    for (int i = 0; i < 4; ++i) b[b.size() - 4 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(c >> (8 * i));
  }
  std::vector<std::uint8_t> good_;
  std::string path_, error_;
};

TEST_F(WeightsFileRejects, AMissingFile) {
  std::optional<LoadedNetwork> out;
  std::string error;
  EXPECT_EQ(load_network_file(temp_path("does_not_exist.brnn"), out, error), Status::kNotFound);
  EXPECT_NE(error.find("does_not_exist.brnn: cannot open"), std::string::npos) << error;
}

TEST_F(WeightsFileRejects, AShortFile) {
  EXPECT_EQ(load({good_.begin(), good_.begin() + 10}, "short.brnn"), Status::kParseError);
  EXPECT_NE(error_.find("too short for a weights file (10 bytes)"), std::string::npos) << error_;
}

TEST_F(WeightsFileRejects, AWrongMagic) {
  std::vector<std::uint8_t> b = good_;
  b[0] = 'X';
  EXPECT_EQ(load(b, "magic.brnn"), Status::kParseError);
  EXPECT_NE(error_.find("not a busrange weights file (wrong magic)"), std::string::npos) << error_;
}

TEST_F(WeightsFileRejects, AnotherVersion) {
  std::vector<std::uint8_t> b = good_;
  b[8] = 2;
  EXPECT_EQ(load(b, "version.brnn"), Status::kParseError);
  EXPECT_NE(error_.find("format version 2, this program reads version 1"), std::string::npos) << error_;
}

TEST_F(WeightsFileRejects, ATruncatedFile) {
  EXPECT_EQ(load({good_.begin(), good_.end() - 100}, "truncated.brnn"), Status::kParseError);
  EXPECT_NE(error_.find("length mismatch: the header says"), std::string::npos) << error_;
}

TEST_F(WeightsFileRejects, ACorruptByte) {
  std::vector<std::uint8_t> b = good_;
  b[b.size() / 2] ^= 0x10;
  EXPECT_EQ(load(b, "corrupt.brnn"), Status::kParseError);
  EXPECT_NE(error_.find("CRC mismatch (stored 0x"), std::string::npos) << error_;
  EXPECT_NE(error_.find("the file is corrupt"), std::string::npos) << error_;
}

TEST_F(WeightsFileRejects, ASizeThisProgramDoesNotHave) {
  // A well-formed 3-8-1 network.
  DatasetSplit split = split_dataset(synthetic_regen_dataset(100, 1), 1);
  TrainConfig c = compact_regen_config();
  c.network.hidden = {{8, false, 0.0}};
  c.epochs = 1;
  c.progress = nullptr;
  const ExportedNetwork e = export_network(train(split.train, split.test, c), split.train);
  EXPECT_EQ(load(encode_weights(e), "small.brnn"), Status::kParseError);
  EXPECT_NE(error_.find("layer sizes 3-8-1 are not built into this program (it has 3-16-16-1, "
                        "3-100-250-200-100-1, 4-16-16-1, 5-16-16-1 and 5-100-250-200-100-1)"),
            std::string::npos)
      << error_;
  // The file itself is fine: the size-independent reader takes it.
  ExportedNetwork any;
  EXPECT_EQ(decode_weights(encode_weights(e).data(), encode_weights(e).size(), "mem", any, error_), Status::kOk);
  EXPECT_EQ(any.sizes, (std::vector<std::size_t>{3, 8, 1}));
}

TEST_F(WeightsFileRejects, SizesThatDisagreeWithThePayload) {
  std::vector<std::uint8_t> b = good_;
  b[16 + 4 + 4] = 17;  // the first hidden width 16 -> 17
  fix_crc(b);
  EXPECT_EQ(load(b, "sizes.brnn"), Status::kParseError);
  EXPECT_NE(error_.find("layer sizes 3-17-16-1 need"), std::string::npos) << error_;
}

TEST_F(WeightsFileRejects, ARequantisationShiftOutsideTheRule) {
  ExportedNetwork e = compact_quick().net;
  e.int16.requant[1][3].negative.shift = 63;
  EXPECT_EQ(load(encode_weights(e), "shift.brnn"), Status::kParseError);
  EXPECT_NE(error_.find("int16 layer 1: requantisation multiplier or shift out of range"), std::string::npos)
      << error_;
}

TEST_F(WeightsFileRejects, ANonFiniteWeight) {
  ExportedNetwork e = compact_quick().net;
  e.weights[2][5] = std::nan("");
  EXPECT_EQ(load(encode_weights(e), "nan.brnn"), Status::kParseError);
  EXPECT_NE(error_.find("layer 2: a weight or bias is not finite"), std::string::npos) << error_;
}

TEST_F(WeightsFileRejects, AWeightBeyondAFloat) {
  // Finite in the file's f64, infinite in the float kernel (the ECU's).
  ExportedNetwork e = compact_quick().net;
  e.weights[0][0] = 1e300;
  EXPECT_EQ(load(encode_weights(e), "huge.brnn"), Status::kParseError);
  EXPECT_NE(error_.find("layer 0: a weight or bias is not finite (or beyond a float's range)"), std::string::npos)
      << error_;
}

TEST_F(WeightsFileRejects, AnInt8WeightOfMinusQmaxMinusOne) {
  ExportedNetwork e = compact_quick().net;
  e.int8.weights[0][0] = -128;
  EXPECT_EQ(load(encode_weights(e), "minus128.brnn"), Status::kParseError);
  EXPECT_NE(error_.find("int8 layer 0: weight below -Wmax"), std::string::npos) << error_;
}

}  // namespace
}  // namespace busrange::train
