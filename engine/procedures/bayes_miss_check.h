// Strategy bayes's "nothing left unfound" check (bayes_strategy.h): two
// probabilities under H1 from the same 512 draws of each field's belief over
// the nodes inside the pupil (Cholesky; the same standard normals, drawn once
// from the session's seed, at every check: common random numbers, so
// deterministic, and P(missed) moves with the answers and not with the draws,
// which the stall rule reads). An "opacity" of a draw is a 4-connected set of
// reachable nodes (NodeLattice::reachable: the rim no beam reaches is not
// asked about) above the criterion, its area the nodes' cells times pitch^2:
//  - p_large: the draw has an opacity of at least `min_opacity_mm2`: what
//    "cataract present" means under H1 (issue 26: the promise is made in
//    square millimetres, default 0.1, BayesOptions::min_opacity_mm2);
//  - p_missed: the draw has such an opacity none of whose nodes the maps call
//    opaque (`called_opaque`): the maps would leave it unfound. An opacity
//    the maps found but whose edge is uncertain is not a miss.
//  - miss_risk: per node, the share of draws in which it lies in such an
//    unfound opacity (where the planner should look next).
// The length scales are averaged by their evidence (field_weights; those
// under 1e-4 are skipped, the rest renormalised). They were averaged with
// equal weight while a clear verdict could rest on the smooth field's
// correlation alone (e3-cortical's thin spokes missed after 72 answers); a
// clear verdict now also needs the covering of bayes_covering.h, so the
// verdict no longer leans on which field believes a place clear unprobed.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Dense>

#include "engine/procedures/bayes_lens_model.h"

namespace catra {

struct Exceedance {
  double p_large = 0.0, p_missed = 0.0;
  std::vector<double> miss_risk;
};

class MissCheck {
 public:
  // The normals for the lattice's inside nodes, from the session's seed; an
  // opacity counts from `min_opacity_mm2` (a lattice node stands for
  // cells_per_node cells of pitch_mm^2).
  MissCheck(const NodeLattice& lattice, std::uint64_t seed, double min_opacity_mm2, double pitch_mm);

  // Over the H1 fields of `model`, averaged by their evidence.
  Exceedance run(const BayesLensModel& model, const std::vector<bool>& called_opaque) const;
  // The smallest opacity counted, in lattice nodes.
  double min_nodes() const { return min_nodes_; }

 private:
  Exceedance run_one(const BayesLensModel& model, const planner::GaussianField& g,
                     const std::vector<bool>& called_opaque) const;

  double min_nodes_ = 1.0;
  Eigen::MatrixXd normals_;   // one row per inside node, 512 draws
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
