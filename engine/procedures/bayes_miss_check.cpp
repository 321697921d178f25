#include "engine/procedures/bayes_miss_check.h"

#include <algorithm>
#include <cmath>

#include "engine/core/rng.h"

namespace catra {

MissCheck::MissCheck(const NodeLattice& lattice, std::uint64_t seed, double min_opacity_mm2, double pitch_mm)
    // To the nearest node (a 0.1 mm^2 disc covers the centres of about 5.2
    // of the phone's 0.019 mm^2 cells: 5 nodes), at least one (the dual LCD's
    // cells are 0.33 mm^2).
    : min_nodes_(std::max(1.0, std::round(min_opacity_mm2 / (lattice.cells_per_node * pitch_mm * pitch_mm)))) {
  int inside = 0;
  for (int n = 0; n < lattice.size(); ++n) inside += lattice.inside[n];
  // The same draws all session long (common random numbers: p_missed moves
  // only with the answers). 256 left a heavy tail: some draw sets keep the
  // estimate of a healthy eye's miss probability above the 5% stop for
  // 1,257 answers (dual LCD, e1-healthy, one of six seeds). 512 on the same
  // eye, seeds 1-8: 106 to 348 answers; the phone planner's p95 unchanged
  // (14 ms), its max 75 ms. (Tuned on the example eye; issue 12's note.)
  constexpr int kDraws = 512;
  normals_.resize(inside, kDraws);
  Rng rng(seed, 0, RngComponent::kStrategy);
  for (int d = 0; d < kDraws; ++d) {
    for (int a = 0; a < inside; ++a) normals_(a, d) = rng.normal();
  }
  normals_f_ = normals_.cast<float>();
}

Exceedance MissCheck::run(const BayesLensModel& model, const std::vector<bool>& called_opaque) const {
  const int M = model.lattice().size();
  const auto& fields = model.fields();
  std::vector<double> w = model.field_weights();
  double kept = 0.0;
  for (double& x : w) kept += (x = x < 1e-4 ? 0.0 : x);
  Exceedance e;
  e.miss_risk.assign(M, 0.0);
  for (std::size_t k = 0; k < fields.size(); ++k) {
    if (w[k] == 0.0) continue;
    const double wk = w[k] / kept;
    const Exceedance one = run_one(model, fields[k], called_opaque);
    e.p_large += wk * one.p_large;
    e.p_missed += wk * one.p_missed;
    for (int n = 0; n < M; ++n) e.miss_risk[n] += wk * one.miss_risk[n];
  }
  return e;
}

Exceedance MissCheck::run_one(const BayesLensModel& model, const planner::GaussianField& g,
                              const std::vector<bool>& called_opaque) const {
  const NodeLattice& L = model.lattice();
  const double f_crit = model.f_crit();
  std::vector<int>& in = ws_.in;
  in.clear();
  for (int n = 0; n < L.size(); ++n) {
    if (L.inside[n]) in.push_back(n);
  }
  const int k = static_cast<int>(in.size());
  const int kDraws = static_cast<int>(normals_.cols());
  Eigen::MatrixXd& cov = ws_.cov;
  Eigen::VectorXd& mean = ws_.mean;
  cov.resize(k, k);
  mean.resize(k);
  // Column by column: Eigen stores columns contiguously.
  for (int b = 0; b < k; ++b) {
    mean[b] = g.mean()[in[b]];
    const auto col = g.covariance().col(in[b]);
    for (int a = 0; a < k; ++a) cov(a, b) = col[in[a]];
  }
  // In single precision (half the time of the Cholesky and the product, the
  // two costs left; a draw needs no more digits), in double where the
  // rounding makes the matrix lose definiteness.
  bool single = false;
  ws_.cov_f = cov.cast<float>();
  ws_.cov_f.diagonal().array() += 1e-6f * static_cast<float>(cov.diagonal().mean());
  ws_.llt_f.compute(ws_.cov_f);
  if (ws_.llt_f.info() == Eigen::Success) {
    ws_.draws_f.noalias() = ws_.llt_f.matrixL() * normals_f_;
    single = true;
  } else {
    cov.diagonal().array() += 1e-9;
    ws_.llt.compute(cov);
    if (ws_.llt.info() != Eigen::Success) return Exceedance{1.0, 1.0, std::vector<double>(L.size(), 0.0)};
    ws_.draws.noalias() = ws_.llt.matrixL() * normals_;  // one triangular matrix product for all draws
  }
  int large = 0, missed = 0;
  std::vector<double> risk(L.size(), 0.0);
  std::vector<int> label(L.size()), stack, component;
  std::vector<double> draw(k);
  for (int d = 0; d < kDraws; ++d) {
    for (int a = 0; a < k; ++a) draw[a] = (single ? static_cast<double>(ws_.draws_f(a, d)) : ws_.draws(a, d)) + mean[a];
    // Flood fill the excursions above the criterion over the inside nodes.
    std::fill(label.begin(), label.end(), 0);
    for (int a = 0; a < k; ++a) label[in[a]] = draw[a] >= f_crit && L.reachable[in[a]] ? -1 : 0;
    bool any_missed = false, any_large = false;
    for (int a = 0; a < k; ++a) {
      if (label[in[a]] != -1) continue;
      double nodes = 0.0;
      bool found = false;
      stack.assign(1, in[a]);
      component.clear();
      label[in[a]] = 1;
      while (!stack.empty()) {
        const int n = stack.back();
        stack.pop_back();
        component.push_back(n);
        nodes += 1.0;
        found = found || called_opaque[n];
        for (int nb : L.neighbours[n]) {
          if (label[nb] == -1) label[nb] = 1, stack.push_back(nb);
        }
      }
      if (nodes < min_nodes_) continue;
      any_large = true;
      if (!found) {
        any_missed = true;
        for (int n : component) risk[n] += 1.0 / kDraws;
      }
    }
    missed += any_missed;
    large += any_large;
  }
  return Exceedance{static_cast<double>(large) / kDraws, static_cast<double>(missed) / kDraws, std::move(risk)};
}

}  // namespace catra
