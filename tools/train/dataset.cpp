#include "tools/train/dataset.hpp"

#include <cmath>

#include <cstdlib>
#include <cstring>
#include <numeric>
#include <sstream>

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

Status read_dataset_csv(const std::string& path, std::size_t outputs, Dataset& out, std::string& error) {
  std::string text;
  if (const Status s = sim::read_text_file(path, text, error); s != Status::kOk) return s;
  std::istringstream lines(text);
  std::string line;
  std::size_t line_no = 0;
  std::size_t columns = 0;
  Dataset d;
  std::vector<double> row;
  while (std::getline(lines, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    if (columns == 0) {  // the header
      columns = 1;
      for (char c : line) columns += c == ',' ? 1 : 0;
      if (columns <= outputs) {
        error = path + ":" + std::to_string(line_no) + ": " + std::to_string(columns) +
                " columns, need more than the " + std::to_string(outputs) + " output column(s)";
        return Status::kParseError;
      }
      d = Dataset(columns - outputs, outputs);
      continue;
    }
    row.clear();
    const char* p = line.c_str();
    for (;;) {
      char* end = nullptr;
      const double v = std::strtod(p, &end);
      if (end == p || !std::isfinite(v)) {
        error = path + ":" + std::to_string(line_no) + ": column " + std::to_string(row.size() + 1) +
                " is not a finite number";
        return Status::kParseError;
      }
      row.push_back(v);
      while (*end == ' ') ++end;
      if (*end == '\0') break;
      if (*end != ',') {
        error = path + ":" + std::to_string(line_no) + ": expected ',' after column " + std::to_string(row.size());
        return Status::kParseError;
      }
      p = end + 1;
    }
    if (row.size() != columns) {
      error = path + ":" + std::to_string(line_no) + ": " + std::to_string(row.size()) + " columns, the header has " +
              std::to_string(columns);
      return Status::kParseError;
    }
    d.add(row.data(), row.data() + d.inputs);
  }
  if (d.size() == 0) {
    error = path + ": no samples";
    return Status::kParseError;
  }
  out = std::move(d);
  return Status::kOk;
}

}  // namespace busrange::train
