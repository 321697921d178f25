#include "engine/procedures/bayes_covering.h"

#include <algorithm>
#include <cmath>

#include <boost/math/constants/constants.hpp>
#include <glm/geometric.hpp>

#include "engine/optics/geometry.h"

namespace catra {

Covering::Covering(const BayesLensModel& model, double min_opacity_mm2)
    : model_(&model), radius_mm_(std::sqrt(min_opacity_mm2 / boost::math::constants::pi<double>())) {
  const NodeLattice& L = model.lattice();
  double reach_mm = 0.0;
  for (const Cell& c : L.tests) reach_mm = std::max(reach_mm, glm::length(model.xy(c)));
  const double R = std::max(0.3, model.pupil_radius_mm().mean);
  const double sample_radius_mm = std::min(R, reach_mm + radius_mm_);
  for (const Cell& c : cells_within_radius(model.prototype(), sample_radius_mm)) {
    const glm::dvec2 p = model.xy(c);
    bool reachable = false;
    for (const Cell& t : L.tests) reachable = reachable || glm::length(model.xy(t) - p) <= radius_mm_ + 1e-9;
    if (!reachable) continue;
    sample_index_[c] = static_cast<int>(samples_.size());
    samples_.push_back(c);
  }
}

void Covering::tell(const Stimulus& s, const BayesLensModel::OwnEvidence& own) {
  // Only a one-pixel beam is a probe of its cell: a wide dot's answer is
  // about the mean over its footprint.
  if (s.dot_radius_px != 0) return;
  if (s.task == Task::kScan) ++probes_[s.cell].scans, ++scans_;
  if (s.task == Task::kBrightness) {
    ++matches_;
    Probe& test = probes_[s.cell];
    Probe& ref = probes_[s.reference_cell];
    ++test.matches, ++ref.matches;
    if (own.test_counts) ++test.judged, test.own_nats += own.test_nats;
    if (own.reference_counts) ++ref.judged, ref.own_nats += own.reference_nats;
  }
}

bool Covering::probed_clear(Cell c, const NodeStats& st, double belief) const {
  if (!probed(c)) return false;
  const NodeLattice& L = model_->lattice();
  auto it = L.index.find(c);
  if (it == L.index.end()) return false;  // not a node: never a test cell
  return st.p[it->second] <= belief;
}

const std::vector<int>& Covering::near(Cell c) const {
  auto it = near_.find(c);
  if (it != near_.end()) return it->second;
  std::vector<int> out;
  const glm::dvec2 centre = model_->xy(c);
  const int k = static_cast<int>(std::ceil(radius_mm_ / model_->pitch_mm())) + 1;
  for (int di = -k; di <= k; ++di) {
    for (int dj = -k; dj <= k; ++dj) {
      const Cell s{c.i + di, c.j + dj};
      auto sit = sample_index_.find(s);
      if (sit == sample_index_.end()) continue;
      if (glm::length(model_->xy(s) - centre) <= radius_mm_ + 1e-9) out.push_back(sit->second);
    }
  }
  return near_.emplace(c, std::move(out)).first->second;
}

std::vector<bool> Covering::covered(const NodeStats& st) const {
  std::vector<bool> out(samples_.size(), false);
  for (const auto& [c, probe] : probes_) {
    if (probe.matches == 0 || !probed_clear(c, st)) continue;
    if (probe.judged > 0 && probe.own_nats < kOwnEvidenceNats) continue;
    for (int s : near(c)) out[s] = true;
  }
  return out;
}

double Covering::share(const std::vector<bool>& c) const {
  if (samples_.empty()) return 1.0;
  return static_cast<double>(std::count(c.begin(), c.end(), true)) / static_cast<double>(samples_.size());
}

int Covering::new_cover(Cell t, const std::vector<bool>& covered) const {
  int n = 0;
  for (int s : near(t)) n += !covered[s];
  return n;
}

}  // namespace catra
