// Strategy bayes's "nothing left unfound" check (bayes_strategy.h): two
// probabilities under H1 from the same 256 draws of each field's belief over
// the nodes inside the pupil (Cholesky; the same standard normals, drawn once
// from the session's seed, at every check: common random numbers, so
// deterministic, and P(missed) moves with the answers and not with the draws,
// which the stall rule reads):
//  - p_exists: some node has a >= criterion (cataract_present under H1);
//  - p_missed: the draw has an opacity (a 4-connected set of nodes above the
//    criterion) of at least kMinOpacityCells cells none of whose nodes the
//    maps call opaque (`called_opaque`), i.e. the maps would leave a
//    cohort-sized opacity unfound: the miss rate, per draw. An opacity
//    the maps found but whose edge is uncertain is not a miss.
//  - miss_risk: per node, the share of draws in which it lies in such an
//    unfound opacity (where the planner should look next).
// Averaged over the length scales with equal weight, not by their evidence:
// a short-range field keeps doubt where no beam has been, which the smooth
// field of highest evidence forgets (measured: a healthy verdict weighted by
// evidence missed the thin peripheral spokes of e3-cortical after 72
// answers). The price is longer healthy sessions.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Dense>

#include "engine/procedures/bayes_lens_model.h"

namespace catra {

// The smallest opacity the rule protects, in cells: the miss-rate
// definition (connected opaque regions of 3 cells or more; on the phone
// 0.06 mm^2, a 0.25 mm spot).
inline constexpr double kMinOpacityCells = 3.0;

struct Exceedance {
  double p_exists = 0.0, p_missed = 0.0;
  std::vector<double> miss_risk;
};

class MissCheck {
 public:
  // The normals for the lattice's inside nodes, from the session's seed.
  MissCheck(const NodeLattice& lattice, std::uint64_t seed);

  // Over the H1 fields of `model`, averaged with equal weight.
  Exceedance run(const BayesLensModel& model, const std::vector<bool>& called_opaque) const;

 private:
  Exceedance run_one(const BayesLensModel& model, const planner::GaussianField& g,
                     const std::vector<bool>& called_opaque) const;

  Eigen::MatrixXd normals_;   // one row per inside node, 256 draws
  Eigen::MatrixXf normals_f_; // the same in single precision
  // The matrices, kept from check to check: a fresh 3.6 MB matrix is fresh
  // pages from the system, and faulting them in cost more than the Cholesky
  // itself (measured on the phone at 673 inside nodes: a check of the three
  // fields 137 ms with fresh buffers, 35 ms reused).
  struct Workspace {
    Eigen::MatrixXd cov;
    Eigen::MatrixXf cov_f;
    Eigen::LLT<Eigen::MatrixXf> llt_f;
    Eigen::LLT<Eigen::MatrixXd> llt;
    Eigen::MatrixXf draws_f;
    Eigen::MatrixXd draws;
    Eigen::VectorXd mean;
    std::vector<int> in;
  };
  mutable Workspace ws_;
};

}  // namespace catra
