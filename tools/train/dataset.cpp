#include "tools/train/dataset.hpp"

#include <cmath>

#include <cstdlib>
#include <cstring>
#include <numeric>
#include <sstream>
#include <string_view>

#include "firmware/nn/regen_shapes.hpp"
#include "sim/common/read_text_file.hpp"
#include "sim/vbus/sensors/random.hpp"

namespace busrange::train {

void Dataset::add(const double* in, const double* out) {
  x.insert(x.end(), in, in + inputs);
  y.insert(y.end(), out, out + outputs);
}

namespace {

struct Fnv1a64 {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  void add_u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) {
      h ^= (v >> (8 * i)) & 0xFFu;
      h *= 0x100000001b3ULL;
    }
  }
  void add_double(double v) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &v, sizeof bits);
    add_u64(bits);
  }
};

// A uniform index in [0, n) from 32 random bits (multiply-shift: no modulo bias worth
// naming, and the same on every platform).
std::size_t uniform_index(sim::Pcg32& rng, std::size_t n) {
  return static_cast<std::size_t>((static_cast<std::uint64_t>(rng.next()) * n) >> 32);
}

}  // namespace

std::uint64_t dataset_hash(const Dataset& d) {
  Fnv1a64 f;
  f.add_u64(d.inputs);
  f.add_u64(d.outputs);
  for (double v : d.x) f.add_double(v);
  for (double v : d.y) f.add_double(v);
  return f.h;
}

DatasetSplit split_dataset(const Dataset& d, std::uint64_t seed, std::size_t sections, std::size_t test_sections) {
  const std::size_t n = d.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  sim::Pcg32 rng(seed);
  for (std::size_t i = n; i > 1; --i) std::swap(order[i - 1], order[uniform_index(rng, i)]);
  std::vector<std::size_t> section_order(sections);
  std::iota(section_order.begin(), section_order.end(), std::size_t{0});
  for (std::size_t i = sections; i > 1; --i) std::swap(section_order[i - 1], section_order[uniform_index(rng, i)]);
  std::vector<bool> is_test(sections, false);
  for (std::size_t s = 0; s < test_sections && s < sections; ++s) is_test[section_order[s]] = true;

  DatasetSplit out{Dataset(d.inputs, d.outputs), Dataset(d.inputs, d.outputs)};
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t section = k * sections / n;  // sections of n/sections samples
    Dataset& to = is_test[section] ? out.test : out.train;
    to.add(d.input(order[k]), d.output(order[k]));
  }
  return out;
}

namespace {

std::string trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return std::string(s);
}

std::string expected_columns() {
  return "expected p_em_W, torque_Nm, speed_rad_s, eta_em and optionally soc, then battery_temp_C, in any order";
}

}  // namespace

Status read_dataset_csv(const std::string& path, Dataset& out, std::string& error) {
  std::string text;
  if (const Status s = sim::read_text_file(path, text, error); s != Status::kOk) return s;
  std::istringstream lines(text);
  std::string line;
  std::size_t line_no = 0;
  std::size_t columns = 0;
  // where[c]: the dataset slot of file column c (inputs 0..n-1 in the network's order, then
  // the output at n).
  std::vector<std::size_t> where;
  std::size_t inputs = 0;
  Dataset d;
  std::vector<double> row, sample;
  const auto fail = [&](std::size_t n, const std::string& what) {
    error = path + ":" + std::to_string(n) + ": " + what;
    return Status::kParseError;
  };
  constexpr std::size_t kKnown = sizeof kRegenInputColumns / sizeof kRegenInputColumns[0];
  while (std::getline(lines, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    if (columns == 0) {  // the header: each column by its name
      std::vector<std::string> names;
      for (std::size_t start = 0;;) {
        const std::size_t comma = line.find(',', start);
        names.push_back(trim(std::string_view(line).substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
        if (comma == std::string::npos) break;
        start = comma + 1;
      }
      std::vector<int> input_at(kKnown, -1);
      int output_at = -1;
      for (std::size_t c = 0; c < names.size(); ++c) {
        int* slot = nullptr;
        if (names[c] == kRegenOutputColumn) slot = &output_at;
        for (std::size_t i = 0; i < kKnown; ++i) {
          if (names[c] == kRegenInputColumns[i]) slot = &input_at[i];
        }
        if (slot == nullptr) return fail(line_no, "unknown column \"" + names[c] + "\" (" + expected_columns() + ")");
        if (*slot >= 0) return fail(line_no, "column \"" + names[c] + "\" given twice");
        *slot = static_cast<int>(c);
      }
      if (output_at < 0) return fail(line_no, "no p_em_W column (" + expected_columns() + ")");
      for (std::size_t i = 0; i < 3; ++i) {
        if (input_at[i] < 0) return fail(line_no, std::string("no ") + kRegenInputColumns[i] + " column (" + expected_columns() + ")");
      }
      if (input_at[nn::kRegenBatteryTemperature] >= 0 && input_at[nn::kRegenSoc] < 0)
        return fail(line_no, "battery_temp_C needs a soc column (the network's inputs come in that order)");
      inputs = input_at[nn::kRegenSoc] < 0 ? 3 : input_at[nn::kRegenBatteryTemperature] < 0 ? 4 : 5;
      columns = names.size();
      where.assign(columns, 0);
      for (std::size_t i = 0; i < inputs; ++i) where[static_cast<std::size_t>(input_at[i])] = i;
      where[static_cast<std::size_t>(output_at)] = inputs;
      d = Dataset(inputs, 1);
      sample.assign(inputs + 1, 0.0);
      continue;
    }
    row.clear();
    const char* p = line.c_str();
    for (;;) {
      char* end = nullptr;
      const double v = std::strtod(p, &end);
      if (end == p || !std::isfinite(v)) {
        return fail(line_no, "column " + std::to_string(row.size() + 1) + " is not a finite number");
      }
      row.push_back(v);
      while (*end == ' ') ++end;
      if (*end == '\0') break;
      if (*end != ',') return fail(line_no, "expected ',' after column " + std::to_string(row.size()));
      p = end + 1;
    }
    if (row.size() != columns) {
      return fail(line_no, std::to_string(row.size()) + " columns, the header has " + std::to_string(columns));
    }
    for (std::size_t c = 0; c < columns; ++c) sample[where[c]] = row[c];
    d.add(sample.data(), sample.data() + inputs);
  }
  if (d.size() < kMinSamples) {
    error = path + ": " + std::to_string(d.size()) + " samples; training and its 8/2 train/test split need at least " +
            std::to_string(kMinSamples) + " (a test RMSE of too few samples means nothing)";
    return Status::kParseError;
  }
  out = std::move(d);
  return Status::kOk;
}

}  // namespace busrange::train
