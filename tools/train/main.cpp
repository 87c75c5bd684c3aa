// busrange-train: trains the regen network and writes its generated header and weights
// file (docs/nn.md). Until `busrange extract` makes a data set from dyno logs, the data
// are a CSV file (--data) or the synthetic regen map (--synthetic N).
//
//   busrange-train --synthetic 3000 --header regen.hpp --name regen --weights regen.brnn
//   busrange-train --data theta.csv --thesis --weights thesis.brnn
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "tools/common/exit_code.hpp"
#include "tools/common/output_path.hpp"
#include "tools/train/dataset.hpp"
#include "firmware/vehicle/vehicle_params.hpp"
#include "tools/train/export.hpp"
#include "tools/train/regen_table_fit.hpp"
#include "tools/train/synthetic.hpp"
#include "tools/train/trainer.hpp"
#include "tools/train/weights_file.hpp"

namespace {

using namespace busrange;

std::vector<std::size_t> parse_list(const std::string& s) {
  std::vector<std::size_t> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    std::size_t used = 0;
    const unsigned long v = std::stoul(item, &used);
    if (used != item.size()) throw std::invalid_argument("'" + item + "' is not a number");
    out.push_back(v);
  }
  return out;
}

std::string join(const std::vector<std::size_t>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + std::to_string(v[i]);
  return s;
}

// --fit-regen-table: the table fitted to the training sections, scored on both.
int print_fitted_table(const train::DatasetSplit& split, const std::vector<double>& soc, const std::vector<double>& prior) {
  try {
    const train::RegenTableFit fit = train::fit_regen_table(split.train, soc, prior);
    const train::RegenTableScore test = train::score_regen_table(split.test, soc, fit.efficiency);
    const train::RegenTableScore test_prior = train::score_regen_table(split.test, soc, prior);
    auto list = [](const std::vector<double>& v, const char* format) {
      std::string out = "[";
      char buf[32];
      for (std::size_t k = 0; k < v.size(); ++k) {
        std::snprintf(buf, sizeof buf, format, v[k]);
        out += (k ? ", " : "") + std::string(buf);
      }
      return out + "]";
    };
    std::printf("# regen_efficiency_vs_soc fitted by least squares to %zu training samples (busrange-train "
                "--fit-regen-table):\n# train RMSE %.0f W (the prior table %.0f W), mean error %+.0f W (%+.0f W); "
                "test RMSE %.0f W (%.0f W)\n",
                fit.samples, fit.rmse_W, fit.prior_rmse_W, fit.mean_error_W, fit.prior_mean_error_W, test.rmse_W,
                test_prior.rmse_W);
    std::printf("# samples near each breakpoint: %s\n", list(fit.weight, "%.0f").c_str());
    std::printf("regen_efficiency_vs_soc.soc = %s\n", list(fit.soc, "%g").c_str());
    std::printf("regen_efficiency_vs_soc.efficiency = %s\n", list(fit.efficiency, "%.4f").c_str());
    if (fit.clamped > 0) std::fprintf(stderr, "busrange-train: %zu efficiencies held to [0, 1]\n", fit.clamped);
    return cli::kExitOk;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "busrange-train: %s\n", e.what());
    return cli::kExitUsage;
  }
}

int run(int argc, char** argv) {
  // --thesis changes the defaults; the other options still override them.
  bool thesis = false;
  for (int i = 1; i < argc; ++i) thesis = thesis || std::string(argv[i]) == "--thesis";
  train::TrainConfig config = thesis ? train::thesis_regen_config() : train::compact_regen_config();
  std::vector<std::size_t> widths, bn_layers, dropout_list;
  double dropout = 0.1;
  for (std::size_t l = 0; l < config.network.hidden.size(); ++l) {
    const train::HiddenLayer& h = config.network.hidden[l];
    widths.push_back(h.width);
    if (h.batch_norm) bn_layers.push_back(l);
    if (h.dropout > 0.0) {
      dropout_list.push_back(l);
      dropout = h.dropout;
    }
  }

  CLI::App app{"busrange-train: train the regen network, write its header and weights file"};
  std::string data, header, name = "regen", weights, reference;
  std::size_t synthetic = 0;
  std::uint64_t synthetic_seed = 1, split_seed = 1;
  std::string hidden = join(widths), batch_norm = join(bn_layers), dropout_layers = join(dropout_list);
  double noise_W = 0.0;
  bool quiet = false, minmax = false;

  auto* src = app.add_option_group("data");
  src->add_option("--data", data, "CSV (busrange extract -o): columns by name, p_em_W, torque_Nm, speed_rad_s, eta_em[, soc[, battery_temp_C]]");
  src->add_option("--synthetic", synthetic, "N samples of the synthetic regen map (tools/train/synthetic.hpp)");
  src->require_option(1);
  app.add_option("--synthetic-seed", synthetic_seed, "seed of the synthetic data")->capture_default_str();
  app.add_option("--noise-w", noise_W, "synthetic: output noise, standard deviation (W)")->capture_default_str();
  app.add_option("--split-seed", split_seed, "seed of the 8/2 train/test split")->capture_default_str();
  app.add_option("--hidden", hidden, "hidden layer widths")->capture_default_str();
  app.add_option("--batch-norm", batch_norm, "hidden layers (0-based) with batch normalisation");
  app.add_option("--dropout-layers", dropout_layers, "hidden layers (0-based) followed by dropout");
  app.add_option("--dropout", dropout, "dropout rate of those layers")->capture_default_str();
  app.add_flag("--thesis", thesis,
               "start from the thesis's Table 4 (hidden 100,250,200,100, batch norm on 0, dropout 0.1 on 3, "
               "minibatch 4, 60 epochs, Adam 1e-3) instead of the compact default");
  app.add_option("--epochs", config.epochs)->capture_default_str();
  app.add_option("--batch-size", config.batch_size)->capture_default_str();
  app.add_option("--learning-rate", config.learning_rate)->capture_default_str();
  app.add_option("--lr-drop-factor", config.learning_rate_drop_factor)->capture_default_str();
  app.add_option("--lr-drop-period", config.learning_rate_drop_period, "epochs (0: never)")->capture_default_str();
  app.add_option("--leaky-slope", config.network.leaky_slope)->capture_default_str();
  app.add_option("--seed", config.seed, "training seed")->capture_default_str();
  app.add_option("--penalty", config.penalty.weight, "physics penalty weight (0: off)")->capture_default_str();
  app.add_flag("--minmax", minmax, "normalise to [0, 1] (default: zero mean, unit deviation)");
  std::vector<double> input_means;
  std::vector<double> output_means;
  auto* means = app.add_option("--input-means", input_means,
                               "the thesis's normalisation (eq. 21-22): x / mean per input, given as a list "
                               "(busrange extract --json prints the analytical model's averages)")
                    ->delimiter(',')
                    ->check(CLI::Number);
  auto* out_means = app.add_option("--output-means", output_means, "with --input-means: y = y_n x mean per output")
                        ->delimiter(',')
                        ->check(CLI::Number);
  means->needs(out_means);
  out_means->needs(means);
  means->excludes("--minmax");
  bool fit_table = false;
  const auto& built_in = busrange::kXcelsiorCharge40.regen_efficiency_vs_soc;
  std::vector<double> table_soc(built_in.x.begin(), built_in.x.begin() + static_cast<std::ptrdiff_t>(built_in.size));
  std::vector<double> table_prior(built_in.y.begin(), built_in.y.begin() + static_cast<std::ptrdiff_t>(built_in.size));
  auto* fit_flag = app.add_flag("--fit-regen-table", fit_table,
               "instead of a network, fit the analytical model's regen-efficiency-vs-SoC table (eq. 11) to the "
               "training sections by least squares; prints the table as vehicle-file lines");
  // Without --fit-regen-table they would be ignored: refused (CLI11's needs(): exit 2).
  app.add_option("--table-soc", table_soc, "--fit-regen-table: the SoC breakpoints (default: the built-in bus's)")
      ->delimiter(',')
      ->needs(fit_flag);
  app.add_option("--table-prior", table_prior,
                 "--fit-regen-table: the efficiencies a breakpoint without data keeps (default: the built-in bus's)")
      ->delimiter(',')
      ->needs(fit_flag);
  app.add_option("--header", header, "write the generated C++ header here");
  app.add_option("--name", name, "the header's namespace busrange::nn::generated::NAME")->capture_default_str();
  app.add_option("--weights", weights, "write the weights file here");
  app.add_option("--reference", reference, "write the test set and the trained network's outputs (CSV) here");
  app.add_flag("--quiet", quiet, "no progress on stderr");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? cli::kExitOk : cli::kExitUsage;
  }

  // Outputs never destroy an input nor each other (tools/common/output_path.hpp).
  for (const std::string* out : {&header, &weights, &reference}) {
    if (std::string why; !cli::output_path_is_safe(*out, {data}, why)) {
      std::fprintf(stderr, "busrange-train: %s\n", why.c_str());
      return cli::kExitIo;
    }
  }
  if ((!header.empty() && (header == weights || header == reference)) || (!weights.empty() && weights == reference)) {
    std::fprintf(stderr, "busrange-train: --header, --weights and --reference must be different files\n");
    return cli::kExitUsage;
  }
  if (fit_table && (!header.empty() || !weights.empty() || !reference.empty())) {
    std::fprintf(stderr, "busrange-train: --fit-regen-table writes no network: drop --header, --weights, --reference\n");
    return cli::kExitUsage;
  }
  if (data.empty() && synthetic < train::kMinSamples) {
    std::fprintf(stderr, "busrange-train: --synthetic %zu: the 8/2 train/test split needs at least %zu samples\n",
                 synthetic, train::kMinSamples);
    return cli::kExitUsage;
  }
  for (double e : table_prior) {
    if (!(e >= 0.0 && e <= 1.0)) {
      std::fprintf(stderr, "busrange-train: --table-prior: an efficiency must be within [0, 1], not %g\n", e);
      return cli::kExitUsage;
    }
  }

  train::Dataset all;
  if (!data.empty()) {
    std::string error;
    if (const Status s = train::read_dataset_csv(data, all, error); s != Status::kOk) {
      std::fprintf(stderr, "busrange-train: %s\n", error.c_str());
      return cli::exit_code_for(s);
    }
  } else {
    all = train::synthetic_regen_dataset(synthetic, synthetic_seed, noise_W);
  }

  try {
    config.network.inputs = all.inputs;
    config.network.outputs = all.outputs;
    config.network.hidden.clear();
    for (std::size_t w : parse_list(hidden)) config.network.hidden.push_back({w, false, 0.0});
    for (std::size_t l : parse_list(batch_norm)) config.network.hidden.at(l).batch_norm = true;
    for (std::size_t l : parse_list(dropout_layers)) config.network.hidden.at(l).dropout = dropout;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "busrange-train: bad layer list: %s\n", e.what());
    return cli::kExitUsage;
  }
  config.normalisation = minmax ? train::NormalisationKind::kMinMax : train::NormalisationKind::kStandardise;
  if (!input_means.empty()) {
    if (input_means.size() != all.inputs || output_means.size() != all.outputs) {
      std::fprintf(stderr, "busrange-train: --input-means has %zu values and --output-means %zu; the data have %zu "
                   "inputs and %zu outputs\n", input_means.size(), output_means.size(), all.inputs, all.outputs);
      return cli::kExitUsage;
    }
    train::Normalisation& n = config.given_normalisation;
    for (double m : input_means) {
      if (!(std::abs(m) > 1e-12) || !std::isfinite(m)) {
        std::fprintf(stderr, "busrange-train: an input mean of %g cannot scale an input\n", m);
        return cli::kExitUsage;
      }
      n.input_offset.push_back(0.0);
      n.input_scale.push_back(1.0 / m);
    }
    for (double m : output_means) {
      if (!(std::abs(m) > 1e-12) || !std::isfinite(m)) {
        std::fprintf(stderr, "busrange-train: an output mean of %g cannot scale an output\n", m);
        return cli::kExitUsage;
      }
      n.output_scale.push_back(m);
      n.output_offset.push_back(0.0);
    }
    config.normalisation = train::NormalisationKind::kGiven;
  }
  config.progress = quiet ? nullptr : &std::cerr;

  const train::DatasetSplit split = train::split_dataset(all, split_seed);
  if (fit_table) return print_fitted_table(split, table_soc, table_prior);
  std::optional<train::TrainResult> trained;
  train::ExportedNetwork net;
  try {
    trained.emplace(train::train(split.train, split.test, config));
    net = train::export_network(*trained, split.train);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "busrange-train: %s\n", e.what());
    return cli::kExitFailed;
  }
  const train::TrainResult& model = *trained;
  if (!quiet) {
    std::fprintf(stderr, "%s: %zu training / %zu test samples, test RMSE %.6g\n",
                 train::shape_name(net.sizes).c_str(), split.train.size(), split.test.size(), model.test_rmse);
  }

  if (!header.empty()) {
    std::ofstream f(header);
    try {
      train::write_header(net, name, f);
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "busrange-train: %s\n", e.what());
      return cli::kExitUsage;
    }
    f.close();
    if (!f) {
      std::fprintf(stderr, "busrange-train: %s: cannot write\n", header.c_str());
      return cli::kExitIo;
    }
  }
  if (!weights.empty()) {
    std::string error;
    if (const Status s = train::write_weights_file(net, weights, error); s != Status::kOk) {
      std::fprintf(stderr, "busrange-train: %s\n", error.c_str());
      return cli::exit_code_for(s);
    }
  }
  if (!reference.empty()) {
    std::ofstream f(reference);
    for (std::size_t i = 0; i < all.inputs; ++i) f << "x" << i << ",";
    for (std::size_t o = 0; o < all.outputs; ++o) f << "target" << o << ",";
    for (std::size_t o = 0; o < all.outputs; ++o) f << "model" << o << (o + 1 < all.outputs ? "," : "\n");
    std::vector<double> y(all.outputs);
    char buf[32];
    for (std::size_t k = 0; k < split.test.size(); ++k) {
      model.predict(split.test.input(k), y.data());
      for (std::size_t i = 0; i < all.inputs; ++i) f << (std::snprintf(buf, sizeof buf, "%.17g", split.test.input(k)[i]), buf) << ",";
      for (std::size_t o = 0; o < all.outputs; ++o) f << (std::snprintf(buf, sizeof buf, "%.17g", split.test.output(k)[o]), buf) << ",";
      for (std::size_t o = 0; o < all.outputs; ++o) {
        f << (std::snprintf(buf, sizeof buf, "%.17g", y[o]), buf) << (o + 1 < all.outputs ? "," : "\n");
      }
    }
    f.close();
    if (!f) {
      std::fprintf(stderr, "busrange-train: %s: cannot write\n", reference.c_str());
      return cli::kExitIo;
    }
  }
  return cli::kExitOk;
}

}  // namespace

int main(int argc, char** argv) { return busrange::cli::with_stdout_flushed(run(argc, argv)); }
