// Dataset: training samples for the network (inputs and outputs in physical units), its
// hash for the exported metadata, and the train/test split.
//
// Host only (tools/train, docs/nn.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "firmware/common/status.hpp"

namespace busrange::train {

struct Dataset {
  std::size_t inputs = 0;
  std::size_t outputs = 0;
  std::vector<double> x;  // size() rows of `inputs` values
  std::vector<double> y;  // size() rows of `outputs` values

  Dataset() = default;
  Dataset(std::size_t n_inputs, std::size_t n_outputs) : inputs(n_inputs), outputs(n_outputs) {}

  std::size_t size() const { return inputs == 0 ? 0 : x.size() / inputs; }
  const double* input(std::size_t k) const { return x.data() + k * inputs; }
  const double* output(std::size_t k) const { return y.data() + k * outputs; }
  // Appends one sample (`inputs` values at in, `outputs` at out).
  void add(const double* in, const double* out);
};

// FNV-1a 64 over the two sizes (u64 little-endian) and the IEEE-754 bits of every value
// (u64 little-endian), inputs then outputs: the same data gives the same hash anywhere.
std::uint64_t dataset_hash(const Dataset& d);

// The thesis's split (chapter 3): the samples are permuted with `seed` (PCG32), cut into
// `sections` sections of (nearly) equal size, and `test_sections` randomly chosen ones
// form the test set (thesis: 10 sections, 2 for testing).
struct DatasetSplit {
  Dataset train;
  Dataset test;
};
DatasetSplit split_dataset(const Dataset& d, std::uint64_t seed, std::size_t sections = 10,
                           std::size_t test_sections = 2);

// The training CSV's columns, by name (what busrange extract writes): the inputs in the network's
// order (firmware/nn/regen_shapes.hpp: torque, speed, machine efficiency, then optionally SoC,
// then optionally battery temperature) and the one output.
inline constexpr const char* kRegenInputColumns[] = {"torque_Nm", "speed_rad_s", "eta_em", "soc", "battery_temp_C"};
inline constexpr const char* kRegenOutputColumn = "p_em_W";
// The fewest samples the 8/2 split can take: one per section (split_dataset's 10).
inline constexpr std::size_t kMinSamples = 10;

// Reads a CSV file: one header line of column names, then one sample per line. The columns are
// taken by name, in any order: p_em_W, torque_Nm, speed_rad_s, eta_em, and optionally soc, then
// battery_temp_C (only with soc). Returns: kOk; kNotFound or kIoError (the file cannot be
// read); kParseError (the content: an unknown, repeated or missing column, a bad number, fewer
// than kMinSamples samples; `error` is "path:line: what").
Status read_dataset_csv(const std::string& path, Dataset& out, std::string& error);

}  // namespace busrange::train
