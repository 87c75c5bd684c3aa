// The analytical model's regen-efficiency-vs-SoC table (eq. 11) fitted by least squares to
// the same training set as the network, so that PBM against PIML is a fair comparison.
//
// The model is P_EM = eta(SoC) T omega with eta piecewise linear between breakpoints, so
// P_EM = sum_k eta_k phi_k(SoC) T omega (phi_k the hat functions): linear in the eta_k.
// Minimises sum_i (P_i - sum_k eta_k phi_k T_i omega_i)^2 + lambda sum_k s (eta_k - prior_k)^2
// with s = sum_i (T_i omega_i)^2 / n: a breakpoint with no data near it keeps the prior
// (the vehicle file's value), one with data follows the data. Efficiencies are held to [0, 1].
//
// Host only (tools/train).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "tools/train/dataset.hpp"

namespace busrange::train {

struct RegenTableFit {
  std::vector<double> soc, efficiency;  // the fitted table
  std::vector<double> weight;           // per breakpoint: sum of phi_k over the samples (how much data)
  std::size_t samples = 0;
  double rmse_W = 0, prior_rmse_W = 0;  // of the fitted and the prior table over the samples
  double mean_error_W = 0, prior_mean_error_W = 0;  // measured - predicted
  std::size_t clamped = 0;  // breakpoints the [0, 1] bound moved
};

// `d`: the extended training set (inputs torque, speed, eta_EM, SoC, ...; output P_EM).
// `soc` strictly increasing in [0, 1], `prior` of the same size. Throws
// std::invalid_argument on sizes that do not fit or a set without the SoC input.
RegenTableFit fit_regen_table(const Dataset& d, const std::vector<double>& soc, const std::vector<double>& prior,
                              double lambda = 1e-3);

// The table's error over a set: RMSE and mean of measured - eta(SoC) T omega.
struct RegenTableScore {
  double rmse_W = 0, mean_error_W = 0;
};
RegenTableScore score_regen_table(const Dataset& d, const std::vector<double>& soc, const std::vector<double>& efficiency);

}  // namespace busrange::train
