#include "tools/train/weights_file.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <type_traits>

namespace busrange::train {

std::string shape_name(const std::vector<std::size_t>& sizes) {
  std::string s;
  for (std::size_t i = 0; i < sizes.size(); ++i) s += (i ? "-" : "") + std::to_string(sizes[i]);
  return s;
}

namespace {

constexpr std::size_t kHeaderBytes = 16;
constexpr std::size_t kMaxSizes = 16;
constexpr std::size_t kMaxLayerSize = nn::QuantTraits<std::int16_t>::kMaxFanIn;

// The raw bits of a value as an unsigned integer of its size (floats by their IEEE bits).
template <typename T>
auto bits_of(T v) {
  using U = std::conditional_t<sizeof(T) == 1, std::uint8_t,
            std::conditional_t<sizeof(T) == 2, std::uint16_t, std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>>;
  static_assert(sizeof(U) == sizeof(T) && std::is_trivially_copyable_v<T>);
  U u = 0;
  std::memcpy(&u, &v, sizeof(T));
  return u;
}

class Writer {
 public:
  template <typename T>
  void put(T v) {
    const auto u = bits_of(v);
    for (std::size_t i = 0; i < sizeof(T); ++i) bytes.push_back(static_cast<std::uint8_t>(u >> (8 * i)));  // little-endian
  }
  template <typename T, typename V>
  void put_all(const std::vector<V>& v) {
    for (const V& x : v) put(static_cast<T>(x));
  }
  std::vector<std::uint8_t> bytes;
};

class Reader {
 public:
  Reader(const std::uint8_t* data, std::size_t size) : p_(data), end_(data + size) {}
  template <typename T>
  T get() {
    T v{};
    if (static_cast<std::size_t>(end_ - p_) < sizeof(T)) {
      short_ = true;
      return v;
    }
    decltype(bits_of(v)) u = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) u = static_cast<decltype(u)>(u | (static_cast<decltype(u)>(p_[i]) << (8 * i)));
    p_ += sizeof(T);
    std::memcpy(&v, &u, sizeof(T));
    return v;
  }
  template <typename T, typename V>
  void get_all(std::vector<V>& v, std::size_t n) {
    v.resize(n);
    for (V& x : v) x = static_cast<V>(get<T>());
  }
  bool short_read() const { return short_; }

 private:
  const std::uint8_t* p_;
  const std::uint8_t* end_;
  bool short_ = false;
};

template <typename W>
void put_quantised(Writer& w, const QuantisedNetwork<W>& q) {
  using Acc = typename QuantisedNetwork<W>::Acc;
  w.put_all<float>(q.input_inv_scale);
  w.put_all<float>(q.output_scale);
  for (std::size_t l = 0; l < q.weights.size(); ++l) {
    w.put_all<W>(q.weights[l]);
    w.put_all<Acc>(q.biases[l]);
  }
  for (const std::vector<nn::UnitRequant>& layer : q.requant) {
    for (const nn::UnitRequant& r : layer) {
      w.put(r.positive.multiplier);
      w.put(r.positive.shift);
      w.put(r.negative.multiplier);
      w.put(r.negative.shift);
    }
  }
}

template <typename W>
void get_quantised(Reader& r, const std::vector<std::size_t>& sizes, QuantisedNetwork<W>& q) {
  using Acc = typename QuantisedNetwork<W>::Acc;
  const std::size_t layers = sizes.size() - 1;
  r.get_all<float>(q.input_inv_scale, sizes.front());
  r.get_all<float>(q.output_scale, sizes.back());
  q.weights.resize(layers);
  q.biases.resize(layers);
  for (std::size_t l = 0; l < layers; ++l) {
    r.get_all<W>(q.weights[l], sizes[l] * sizes[l + 1]);
    r.get_all<Acc>(q.biases[l], sizes[l + 1]);
  }
  q.requant.resize(layers - 1);
  for (std::size_t l = 0; l + 1 < layers; ++l) {
    q.requant[l].resize(sizes[l + 1]);
    for (nn::UnitRequant& rq : q.requant[l]) {
      rq.positive.multiplier = r.get<std::uint16_t>();
      rq.positive.shift = r.get<std::uint8_t>();
      rq.negative.multiplier = r.get<std::uint16_t>();
      rq.negative.shift = r.get<std::uint8_t>();
    }
  }
}

std::size_t payload_bytes(const std::vector<std::size_t>& sizes) {
  const std::size_t in = sizes.front(), out = sizes.back(), layers = sizes.size() - 1;
  std::size_t weights = 0, biases = 0;
  for (std::size_t l = 0; l < layers; ++l) {
    weights += sizes[l] * sizes[l + 1];
    biases += sizes[l + 1];
  }
  std::size_t n = 4 + 4 * sizes.size();  // S, sizes
  n += 8 * 3 + 8 + 8;                    // seed, hash, samples, RMSE, slope
  n += 8 * (2 * in + 2 * out);           // normalisation
  n += 8 * (weights + biases);           // float64
  const std::size_t hidden_units = biases - out;
  n += 4 * in + 4 * out + weights * 1 + biases * 4 + hidden_units * 6;  // int8
  n += 4 * in + 4 * out + weights * 2 + biases * 8 + hidden_units * 6;  // int16
  return n;
}

// Finite, and within float's range: the ECU and the float kernel run the weights in float.
bool all_finite(const std::vector<double>& v) {
  for (double x : v) {
    if (!(std::abs(x) <= static_cast<double>(std::numeric_limits<float>::max()))) return false;
  }
  return true;
}

// The first value outside the quantisation rule, or "" (firmware/nn/quantized.hpp).
template <typename W>
std::string check_quantised(const QuantisedNetwork<W>& q, const char* tag) {
  const std::string t(tag);
  for (float s : q.input_inv_scale) {
    if (!std::isfinite(s) || !(s > 0.0f)) return t + " input scale is not a positive number";
  }
  for (float s : q.output_scale) {
    if (!std::isfinite(s)) return t + " output scale is not finite";
  }
  for (std::size_t l = 0; l < q.weights.size(); ++l) {
    for (W w : q.weights[l]) {
      if (w < -nn::QuantTraits<W>::kMax) return t + " layer " + std::to_string(l) + ": weight below -Wmax";
    }
    for (auto b : q.biases[l]) {
      if (b > nn::QuantTraits<W>::kBiasLimit || b < -nn::QuantTraits<W>::kBiasLimit) {
        return t + " layer " + std::to_string(l) + ": bias beyond the accumulator bound";
      }
    }
  }
  for (std::size_t l = 0; l < q.requant.size(); ++l) {
    for (const nn::UnitRequant& r : q.requant[l]) {
      if (!nn::valid(r.positive) || !nn::valid(r.negative)) {
        return t + " layer " + std::to_string(l) + ": requantisation multiplier or shift out of range";
      }
    }
  }
  return "";
}

}  // namespace

std::vector<std::uint8_t> encode_weights(const ExportedNetwork& e) {
  Writer w;
  for (int i = 0; i < 8; ++i) w.put(static_cast<std::uint8_t>(kWeightsFileMagic[i]));
  w.put(kWeightsFileVersion);
  w.put(static_cast<std::uint32_t>(payload_bytes(e.sizes)));
  w.put(static_cast<std::uint32_t>(e.sizes.size()));
  w.put_all<std::uint32_t>(e.sizes);
  w.put(e.metadata.seed);
  w.put(e.metadata.training_set_hash);
  w.put(e.metadata.training_samples);
  w.put(e.metadata.test_rmse);
  w.put(e.leaky_slope);
  w.put_all<double>(e.input_offset);
  w.put_all<double>(e.input_scale);
  w.put_all<double>(e.output_scale);
  w.put_all<double>(e.output_offset);
  for (std::size_t l = 0; l < e.dense_layers(); ++l) {
    w.put_all<double>(e.weights[l]);
    w.put_all<double>(e.biases[l]);
  }
  put_quantised(w, e.int8);
  put_quantised(w, e.int16);
  w.put(crc32(w.bytes.data(), w.bytes.size()));
  return std::move(w.bytes);
}

Status decode_weights(const std::uint8_t* data, std::size_t size, const std::string& source, ExportedNetwork& out,
                      std::string& error) {
  auto fail = [&](const std::string& what) {
    error = source + ": " + what;
    return Status::kParseError;
  };
  if (size < kHeaderBytes + 4) {
    return fail("too short for a weights file (" + std::to_string(size) + " bytes)");
  }
  if (std::memcmp(data, kWeightsFileMagic, 8) != 0) return fail("not a busrange weights file (wrong magic)");
  Reader header(data + 8, 8);
  const auto version = header.get<std::uint32_t>();
  const auto payload = header.get<std::uint32_t>();
  if (version != kWeightsFileVersion) {
    return fail("weights file format version " + std::to_string(version) + ", this program reads version " +
                std::to_string(kWeightsFileVersion));
  }
  if (static_cast<std::size_t>(payload) + kHeaderBytes + 4 != size) {
    return fail("length mismatch: the header says " + std::to_string(payload) + " payload bytes, the file has " +
                std::to_string(size - kHeaderBytes - 4) + " (truncated or extended)");
  }
  const auto stored = Reader(data + size - 4, 4).get<std::uint32_t>();
  const std::uint32_t computed = crc32(data, size - 4);
  if (stored != computed) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "CRC mismatch (stored 0x%08x, computed 0x%08x): the file is corrupt",
                  static_cast<unsigned>(stored), static_cast<unsigned>(computed));
    return fail(buf);
  }

  Reader r(data + kHeaderBytes, payload);
  ExportedNetwork e;
  const auto count = r.get<std::uint32_t>();
  if (count < 2 || count > kMaxSizes) return fail(std::to_string(count) + " layer sizes (2.." + std::to_string(kMaxSizes) + ")");
  r.get_all<std::uint32_t>(e.sizes, count);
  for (std::size_t s : e.sizes) {
    if (s == 0 || s > kMaxLayerSize) {
      return fail("layer sizes " + shape_name(e.sizes) + ": a size outside 1.." + std::to_string(kMaxLayerSize));
    }
  }
  if (payload_bytes(e.sizes) != payload) {
    return fail("layer sizes " + shape_name(e.sizes) + " need " + std::to_string(payload_bytes(e.sizes)) +
                " payload bytes, the header says " + std::to_string(payload));
  }
  const std::size_t in = e.sizes.front(), outs = e.sizes.back(), layers = e.dense_layers();
  e.metadata.seed = r.get<std::uint64_t>();
  e.metadata.training_set_hash = r.get<std::uint64_t>();
  e.metadata.training_samples = r.get<std::uint64_t>();
  e.metadata.test_rmse = r.get<double>();
  e.leaky_slope = r.get<double>();
  r.get_all<double>(e.input_offset, in);
  r.get_all<double>(e.input_scale, in);
  r.get_all<double>(e.output_scale, outs);
  r.get_all<double>(e.output_offset, outs);
  e.weights.resize(layers);
  e.biases.resize(layers);
  for (std::size_t l = 0; l < layers; ++l) {
    r.get_all<double>(e.weights[l], e.sizes[l] * e.sizes[l + 1]);
    r.get_all<double>(e.biases[l], e.sizes[l + 1]);
  }
  get_quantised(r, e.sizes, e.int8);
  get_quantised(r, e.sizes, e.int16);
  if (r.short_read()) return fail("payload shorter than its sizes need");  // unreachable after the size check

  if (!(e.leaky_slope >= 0.0 && e.leaky_slope < 1.0)) return fail("leaky slope outside [0, 1)");
  if (!all_finite(e.input_offset) || !all_finite(e.input_scale) || !all_finite(e.output_scale) ||
      !all_finite(e.output_offset)) {
    return fail("a normalisation constant is not finite (or beyond a float's range)");
  }
  for (std::size_t l = 0; l < layers; ++l) {
    if (!all_finite(e.weights[l]) || !all_finite(e.biases[l])) {
      return fail("layer " + std::to_string(l) + ": a weight or bias is not finite (or beyond a float's range)");
    }
  }
  if (std::string what = check_quantised(e.int8, "int8"); !what.empty()) return fail(what);
  if (std::string what = check_quantised(e.int16, "int16"); !what.empty()) return fail(what);
  out = std::move(e);
  return Status::kOk;
}

Status write_weights_file(const ExportedNetwork& net, const std::string& path, std::string& error) {
  const std::vector<std::uint8_t> bytes = encode_weights(net);
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (f) f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (f) f.close();
  if (!f) {
    error = path + ": cannot write: " + std::strerror(errno);
    return Status::kIoError;
  }
  return Status::kOk;
}

Status read_weights_file(const std::string& path, ExportedNetwork& out, std::string& error) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    const int err = errno;
    error = path + ": cannot open: " + std::strerror(err);
    return err == ENOENT ? Status::kNotFound : Status::kIoError;
  }
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (f.bad()) {
    error = path + ": cannot read";
    return Status::kIoError;
  }
  return decode_weights(bytes.data(), bytes.size(), path, out, error);
}

}  // namespace busrange::train
