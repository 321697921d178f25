#include "engine/procedures/bayes_lens_model.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <boost/math/constants/constants.hpp>
#include <glm/geometric.hpp>

#include "engine/optics/geometry.h"
#include "engine/procedures/map_assembly.h"

namespace catra {

namespace {

using planner::BinaryObservation;
using planner::GaussianField;
using planner::LinearForm;
using planner::std_normal_cdf;
using planner::std_normal_pdf;

// Prior probabilities of the hypotheses: no opacity (H0) against some (H1
// local opacities, H2 a uniform cataract) even, as a screening device should
// start; H2 a fifth of the cataracts (twice the cohorts' share of uniform
// cataracts: the diffuse nuclear ones look much the same to a scan).
constexpr double kPriorH0 = 0.5;
constexpr double kPriorH1 = 0.4;
constexpr double kPriorH2 = 0.1;
// The most latent nodes of a field (the constructor widens the node stride
// to keep under it): what keeps the planner's p95 under 20 ms at every pupil
// (catra_bayes_bench; its maximum is an answer with the miss rule's Monte
// Carlo, about 80 ms at 804 nodes).
constexpr double kMaxNodes = 1300.0;
const double kLn10 = std::log(10.0);

}  // namespace

glm::dvec2 BayesLensModel::xy(Cell c) const { return lens_from_pixel_mm(proto_, c); }

BayesLensModel::BayesLensModel(const Prototype& prototype, const SessionOptions& options, Estimate pupil_radius_mm)
    : proto_(prototype), pupil_(pupil_radius_mm), opacity_criterion_(options.opacity_criterion) {
  using P = BayesPopulation;
  NodeLattice& L = lattice_;
  pitch_mm_ = scan_pitch_mm(prototype);
  beam_mm_ = catra::beam_radius_mm(prototype, 0);
  // Nodes no finer than about the phone's pitch: finer lattices (the DLP's
  // 47 um) interpolate between nodes; the maps need no more.
  L.stride = std::max(1, static_cast<int>(std::ceil(0.13 / pitch_mm_ - 1e-9)));
  // And no more than kMaxNodes nodes: a field's update is O(nodes^2) and the
  // miss rule's Cholesky O(nodes^3), so a dilated pupil (4 mm on the phone:
  // 2,600 cells; a stride-1 lattice up to about 2.6 mm) is modelled on every
  // other cell (0.28 mm, still finer than the smallest opacity the miss rule
  // protects, a 0.3 mm spoke).
  {
    const double R0 = std::max(0.3, pupil_radius_mm.mean);
    auto node_count = [&](int s) {
      const double r = R0 + 1.5 * s * pitch_mm_;
      return boost::math::constants::pi<double>() * r * r / (s * pitch_mm_ * s * pitch_mm_);
    };
    while (node_count(L.stride) > kMaxNodes) ++L.stride;
  }
  L.cells_per_node = static_cast<double>(L.stride * L.stride);
  link_.kind = options.bayes.prior == BayesPrior::kSparse       ? BayesLink::Kind::kProbit
               : options.bayes.prior == BayesPrior::kStationary ? BayesLink::Kind::kIdentity
                                                                : BayesLink::Kind::kLogDensity;
  const bool sparse = link_.kind != BayesLink::Kind::kIdentity;
  update_method_ =
      options.bayes.inference == BayesInference::kLinearised ? planner::Update::kLinearised : planner::Update::kQuadrature;
  f_crit_ = link_.latent_of(options.opacity_criterion);

  const double R = std::max(0.3, pupil_radius_mm.mean);
  const double margin = 1.5 * L.stride * pitch_mm_;
  for (const Cell& c : cells_within_radius(prototype, R + margin)) {
    if (c.i % L.stride != 0 || c.j % L.stride != 0) continue;
    L.index[c] = static_cast<int>(L.nodes.size());
    L.nodes.push_back(c);
    L.xy_mm.push_back(xy(c));
    L.inside.push_back(glm::length(xy(c)) <= R);
  }
  const int M = L.size();
  L.neighbours.resize(M);
  for (int n = 0; n < M; ++n) {
    for (const Cell d : {Cell{L.stride, 0}, Cell{-L.stride, 0}, Cell{0, L.stride}, Cell{0, -L.stride}}) {
      auto it = L.index.find(Cell{L.nodes[n].i + d.i, L.nodes[n].j + d.j});
      if (it != L.index.end()) L.neighbours[n].push_back(it->second);
    }
  }
  rho_index_ = M;
  theta_index_ = M + 1;

  // Test cells: node-aligned, the beam inside the pupil with a two-SD margin.
  const double safe = R - 2.0 * pupil_radius_mm.sd;
  for (int n = 0; n < M; ++n) {
    if (glm::length(L.xy_mm[n]) + beam_mm_ <= safe) L.tests.push_back(L.nodes[n]);
  }
  if (L.tests.empty()) L.tests.push_back(Cell{0, 0});
  double reach_mm = 0.0;
  for (const Cell& c : L.tests) reach_mm = std::max(reach_mm, glm::length(xy(c)));
  reach_mm += L.stride * pitch_mm_ + 1e-9;
  for (int n = 0; n < M; ++n) L.reachable.push_back(L.inside[n] && glm::length(L.xy_mm[n]) <= reach_mm);
  // H1 prior: f = g + e, g a common offset, e Matern-3/2 with length l.
  // Sparse (probit link): 5% of the lens opaque a priori (P(a >= crit) =
  // 0.05 per cell), total SD 1.28 split 1.0 local / 0.8 common.
  // Density (log optical density): the same 5%, on a wider latent scale
  // (total SD 2.84 split 2.2 / 1.8: the clear lens's median attenuation
  // 0.2%, as the probit's), the edge rise scaled alike. Chosen on the tuning
  // cohorts tune-coverage and tune-small-opacities (seeds 25, 21; phone)
  // against total SDs 1.28, 2.2 and 3.5, by the coverage over opaque cells:
  // 0.891 and 0.921 (mean over members; probit 0.859 and 0.739), attenuation
  // error over the opaque cells 0.028 and 0.033 (0.031, 0.038), at 485 and
  // 425 median answers (502, 350).
  // Stationary (identity link): a ~ N(0.05, 0.25^2) per cell, same split.
  const bool density = link_.kind == BayesLink::Kind::kLogDensity;
  const double s_local = density ? 2.2 : sparse ? 1.0 : 0.2;
  const double s_common = density ? 1.8 : sparse ? 0.8 : 0.15;
  const double total_sd = std::hypot(s_local, s_common);
  const double mu = sparse ? f_crit_ - 1.645 * total_sd : 0.05;
  // Length scales anchored to the cohort's opacity sizes (log-normal areas,
  // median 0.8 mm^2, 2.5th percentile about 0.27 mm^2: blobs 0.3-1 mm
  // across; spokes about 0.3 mm wide and 1-2 mm long). Measured on the
  // screening study: {0.25, 0.5, 1} mm kept doubt about opacities smaller
  // than any in the cohort and took a median 1,038 answers to clear a
  // healthy eye (sensitivity 0.93); {0.5, 1, 2} takes 288 and reaches
  // sensitivity and specificity 1.0 by 4 minutes.
  for (double l : {0.5, 1.0, 2.0}) {
    // The prior mean rises towards the pupil edge: cortical opacities start
    // at the lens equator and reach inwards as spokes (LOCS III grades
    // cortical cataract by how far they reach), so the periphery is where an
    // opacity is likeliest a priori (12% of cells at the edge against 5% on
    // average). Without it a smooth field trusted central answers about the
    // periphery and declared e3-cortical's peripheral spokes absent.
    Eigen::VectorXd mean(M + 2);
    for (int a = 0; a < M; ++a) mean[a] = mu + (density ? 1.33 : sparse ? 0.6 : 0.05) * glm::dot(L.xy_mm[a], L.xy_mm[a]) / (R * R);
    mean[M] = P::kRhoMean;
    mean[M + 1] = P::kFadingThresholdMean;
    Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(M + 2, M + 2);
    for (int a = 0; a < M; ++a) {
      for (int b = a; b < M; ++b) {
        const double d = glm::length(L.xy_mm[a] - L.xy_mm[b]) * std::sqrt(3.0) / l;
        const double k = s_common * s_common + s_local * s_local * (1.0 + d) * std::exp(-d);
        cov(a, b) = cov(b, a) = k;
      }
    }
    cov(M, M) = P::kRhoSd * P::kRhoSd;
    cov(M + 1, M + 1) = P::kFadingThresholdSd * P::kFadingThresholdSd;
    fields_.emplace_back(std::move(mean), std::move(cov));
  }

  // H0: haze uniform on [0, crit); H2: a uniform cataract, uniform on
  // [crit, 0.95]; rho and theta normal with their population priors.
  const UniformLensModel ulm{P::kLapse, P::fading_sd(), P::weber()};
  h0_.emplace(0.0, options.opacity_criterion, 10, P::kRhoMean, P::kRhoSd, P::kFadingThresholdMean,
              P::kFadingThresholdSd, ulm);
  h2_.emplace(options.opacity_criterion, 0.95, 15, P::kRhoMean, P::kRhoSd, P::kFadingThresholdMean,
              P::kFadingThresholdSd, ulm);
}

double BayesLensModel::tell(const Stimulus& s, bool yes) {
  ++field_answers_;
  const HypothesisProbabilities pr = hypothesis_probabilities();
  const std::vector<double> w = field_weights();
  const UniformLensQuestion q = uniform_question(s);
  // The eye's offset is reweighed by this answer after the lens has taken it
  // with the forced answers the offset's belief gave before it; the
  // reweighing needs the answer's predictive without any clipping, mixed
  // over the hypotheses and the length scales, from before too.
  const auto [only_test, only_ref] = clip_shares(s);
  std::function<void()> reweigh_eye = [] {};
  if (only_test > 0.0 || only_ref > 0.0) {
    double p_free_h1 = 0.0;
    for (std::size_t k = 0; k < fields_.size(); ++k) {
      BinaryObservation free_obs = observation(fields_[k], s, true);
      free_obs.forced_yes = free_obs.forced_no = 0.0;
      p_free_h1 += w[k] * fields_[k].predict(free_obs).p_yes;
    }
    UniformLensQuestion free_q = q;
    free_q.forced_yes = free_q.forced_no = 0.0;
    const double p_free =
        pr.h0 * h0_->predictive_p_yes(free_q) + pr.h1 * p_free_h1 + pr.h2 * h2_->predictive_p_yes(free_q);
    const bool scan = s.task == Task::kScan;
    const EyeOffsetFilter::Beam test = clip_beam(s.cell, catra::beam_radius_mm(proto_, s.dot_radius_px), scan);
    const EyeOffsetFilter::Beam ref = scan ? test : clip_beam(s.reference_cell, beam_mm_, false);
    reweigh_eye = [this, test, ref, scan, p_free, yes] {
      eye_.update(test, scan ? nullptr : &ref, scan, p_free, BayesPopulation::kLapse, yes);
      clip_cache_.clear();
    };
  }
  // Each update returns log P(this answer | the answers before).
  double p1 = 0.0;
  for (std::size_t k = 0; k < fields_.size(); ++k) {
    p1 += w[k] * std::exp(fields_[k].update(observation(fields_[k], s, yes), update_method_));
  }
  const double p_yes0 = h0_->predictive_p_yes(q), p_yes2 = h2_->predictive_p_yes(q);
  h0_->update(q, yes);
  h2_->update(q, yes);
  reweigh_eye();
  const double p_yes1 = yes ? p1 : 1.0 - p1;
  return std::clamp(pr.h0 * p_yes0 + pr.h1 * p_yes1 + pr.h2 * p_yes2, 0.0, 1.0);
}

std::vector<double> BayesLensModel::field_weights() const {
  double mx = -std::numeric_limits<double>::infinity();
  for (const auto& f : fields_) mx = std::max(mx, f.log_evidence());
  std::vector<double> w;
  double s = 0.0;
  for (const auto& f : fields_) s += w.emplace_back(std::exp(f.log_evidence() - mx));
  for (double& x : w) x /= s;
  return w;
}

double BayesLensModel::log_evidence_h1() const {
  double mx = -std::numeric_limits<double>::infinity();
  for (const auto& f : fields_) mx = std::max(mx, f.log_evidence());
  double s = 0.0;
  for (const auto& f : fields_) s += std::exp(f.log_evidence() - mx);
  return mx + std::log(s / fields_.size());
}

HypothesisProbabilities BayesLensModel::hypothesis_probabilities() const {
  const double l0 = std::log(kPriorH0) + h0_->log_evidence();
  const double l1 = std::log(kPriorH1) + log_evidence_h1();
  const double l2 = std::log(kPriorH2) + h2_->log_evidence();
  const double mx = std::max({l0, l1, l2});
  HypothesisProbabilities p{std::exp(l0 - mx), std::exp(l1 - mx), std::exp(l2 - mx)};
  const double s = p.h0 + p.h1 + p.h2;
  p.h0 /= s, p.h1 /= s, p.h2 /= s;
  return p;
}

std::pair<double, double> BayesLensModel::mixture(const HypothesisProbabilities& pr, double e1, double v1,
                                                  const UniformLensHypothesis::Summary& u0,
                                                  const UniformLensHypothesis::Summary& u2) const {
  const double mean = pr.h1 * e1 + pr.h0 * u0.a_mean + pr.h2 * u2.a_mean;
  const double second = pr.h1 * (v1 + e1 * e1) + pr.h0 * (u0.a_var + u0.a_mean * u0.a_mean) +
                        pr.h2 * (u2.a_var + u2.a_mean * u2.a_mean);
  return {mean, std::max(0.0, second - mean * mean)};
}

LinearForm BayesLensModel::cell_form(Cell c) const {
  const NodeLattice& L = lattice_;
  const int stride = L.stride;
  LinearForm f;
  const auto corners = map_assembly::lattice_weights(c, stride, [&](Cell n) { return L.index.count(n) > 0; });
  for (const auto& [corner, w] : corners) f.terms.emplace_back(L.index.at(corner), w);
  if (f.terms.empty()) {
    // Outside the node lattice: the nearest node.
    int best = 0;
    double bd = std::numeric_limits<double>::infinity();
    for (int n = 0; n < L.size(); ++n) {
      const double d = glm::length(L.xy_mm[n] - xy(c));
      if (d < bd) bd = d, best = n;
    }
    f.terms = {{best, 1.0}};
  }
  return f;
}

std::vector<std::pair<int, double>> BayesLensModel::footprint_weights(glm::dvec2 centre, double radius_mm,
                                                                     double blur_sd_mm) const {
  std::vector<std::pair<int, double>> w;
  const double reach = radius_mm + 3.0 * blur_sd_mm;
  double total = 0.0;
  for (int n = 0; n < lattice_.size(); ++n) {
    const double d = glm::length(lattice_.xy_mm[n] - centre);
    if (d > reach) continue;
    const double e = d <= radius_mm ? 1.0 : std::exp(-0.5 * std::pow((d - radius_mm) / blur_sd_mm, 2));
    total += w.emplace_back(n, e).second;
  }
  if (w.empty()) return {{cell_form(pixel_from_lens(proto_, centre)).terms.front().first, 1.0}};
  for (auto& [n, x] : w) x /= total;
  return w;
}

std::vector<std::pair<int, double>> BayesLensModel::test_weights(const Stimulus& s) const {
  // A one-pixel dot is a point of the field (its beam is the cell's width);
  // a wide dot covers the nodes within its footprint radius.
  const double radius_mm = s.dot_radius_px == 0 ? 0.0 : catra::beam_radius_mm(proto_, s.dot_radius_px);
  return footprint_weights(xy(s.cell), radius_mm, blurred() ? offset_sd_mm_ : 0.0);
}

// The footprint-mean share A of a wide or blurred dot, statistically
// linearised under field g: A = sum over the footprint's nodes of
// w_n (1 - a(f_n)). The coefficients E[a'(f_n)] give Cov(A, f) exactly
// (Stein's lemma); the variance of A they imply falls short of its own,
// approximated by sum_nm w_n w_m sd(a_n) sd(a_m) corr(f_n, f_m); the
// shortfall is returned in `residual_var` and enters the likelihood as noise.
LinearForm BayesLensModel::share_form(const GaussianField& g, const std::vector<std::pair<int, double>>& weights,
                                      double& residual_var) const {
  LinearForm f;
  const std::size_t K = weights.size();
  std::vector<double> slope(K), sd_a(K), sd_f(K);
  for (std::size_t k = 0; k < K; ++k) {
    const auto [n, w] = weights[k];
    const double m = g.mean()[n], v = std::max(1e-12, g.covariance()(n, n));
    slope[k] = link_.d_mean_a(m, v);
    sd_a[k] = std::sqrt(link_.var_a(m, v));
    sd_f[k] = std::sqrt(v);
    f.terms.emplace_back(n, -w * slope[k]);
    f.offset += w * (1.0 - link_.mean_a(m, v)) + w * slope[k] * m;
  }
  double var_true = 0.0, var_lin = 0.0;
  for (std::size_t a = 0; a < K; ++a) {
    for (std::size_t b = 0; b < K; ++b) {
      const double c = g.covariance()(weights[a].first, weights[b].first);
      const double ww = weights[a].second * weights[b].second;
      var_true += ww * sd_a[a] * sd_a[b] * c / (sd_f[a] * sd_f[b]);
      var_lin += ww * slope[a] * slope[b] * c;
    }
  }
  residual_var = std::max(0.0, var_true - var_lin);
  return f;
}

const std::vector<std::pair<int, double>>& BayesLensModel::blur_at(Cell c) const {
  auto it = blur_cache_.find(c);
  if (it == blur_cache_.end()) it = blur_cache_.emplace(c, footprint_weights(xy(c), 0.0, offset_sd_mm_)).first;
  return it->second;
}

// The spread over the nodes' expected shares only: adding the pupil share's
// variation (a beam pushed towards the iris is clipped) or averaging the
// share over the offsets was measured worse on the tuning drift sweep
// (stability-drift-mm-per-sqrt-min.toml, seed 4, bayes): at drift 0.2 and
// 0.3 median Dice 0.76 and 0.64 against 0.80 and 0.87, sessions ending at
// half the length with the edge cells' answers discounted to nothing.
double BayesLensModel::position_noise(const GaussianField& g, const Stimulus& s,
                                      const std::function<double(double)>& eta_of_share) const {
  double mean = 0.0, second = 0.0;
  for (const auto& [n, x] : blur_at(s.cell)) {
    const double share = 1.0 - link_.mean_a(g.mean()[n], std::max(1e-12, g.covariance()(n, n)));
    const double e = eta_of_share(share);
    mean += x * e, second += x * e * e;
  }
  return std::max(0.0, second - mean * mean);
}

void BayesLensModel::advance_eye(bool recentred, double offset_variance_mm2, double bound_mm) {
  if (recentred) {
    eye_.recentre();
    eye_variance_mm2_ = 0.0;
  } else if (offset_variance_mm2 > eye_variance_mm2_) {
    // The belief takes on the spread the marginal model adds; where a calm
    // stretch lowers the marginal (fast walks ruled out) it keeps what it
    // has, which the answers may have narrowed already.
    eye_.diffuse(offset_variance_mm2 - eye_variance_mm2_, bound_mm);
    eye_variance_mm2_ = offset_variance_mm2;
  }
  clip_cache_.clear();
  const double sd = eye_.rms_mm();
  if (sd != offset_sd_mm_) blur_cache_.clear();
  offset_sd_mm_ = sd;
}

EyeOffsetFilter::Beam BayesLensModel::clip_beam(Cell c, double beam_radius_mm, bool scan) const {
  const auto key = std::make_tuple(c, beam_radius_mm, scan);
  auto it = landing_cache_.find(key);
  if (it == landing_cache_.end()) {
    const double loss = scan ? scan_clip_loss() : match_clip_loss();
    it = landing_cache_.emplace(key, clip_landing_mm(beam_radius_mm, pupil_.mean, glm::length(xy(c)), loss)).first;
  }
  return {xy(c), it->second};
}

std::pair<double, double> BayesLensModel::clip_shares(const Stimulus& s) const {
  const bool scan = s.task == Task::kScan;
  const double beam = catra::beam_radius_mm(proto_, s.dot_radius_px);
  const auto key = std::make_tuple(s.cell, beam, scan, scan ? s.cell : s.reference_cell);
  auto it = clip_cache_.find(key);
  if (it != clip_cache_.end()) return it->second;
  const EyeOffsetFilter::Beam test = clip_beam(s.cell, beam, scan);
  std::pair<double, double> shares;
  if (scan) {
    shares = eye_.clip_shares(test, nullptr);
  } else {
    const EyeOffsetFilter::Beam ref = clip_beam(s.reference_cell, beam_mm_, false);
    shares = eye_.clip_shares(test, &ref);
  }
  return clip_cache_.emplace(key, shares).first->second;
}

double BayesLensModel::test_phi(const Stimulus& s) const {
  const double r_f = catra::beam_radius_mm(proto_, s.dot_radius_px);
  return std::max(1e-6, pupil_share(r_f, pupil_.mean, glm::length(xy(s.cell))));
}

BinaryObservation BayesLensModel::observation(const GaussianField& g, const Stimulus& s, bool yes) const {
  const double fading_sd = BayesPopulation::fading_sd();
  const double weber = BayesPopulation::weber();
  BinaryObservation o;
  o.lapse = BayesPopulation::kLapse;
  o.yes = yes;
  const glm::dvec2 c_xy = xy(s.cell);
  const double r_c = glm::length(c_xy);
  const double phi_c = test_phi(s);
  const BayesLink L = link_;
  if (s.task == Task::kScan) {
    // eye-model.md 6, scan: delta = 1 - phi A; P(faded) = Phi((delta - theta) / sd).
    // theta, the person's threshold, enters linearly: zeta = -theta / sd.
    o.zeta.terms.emplace_back(theta_index_, -1.0 / fading_sd);
    o.forced_yes = clip_shares(s).first;
    if (s.dot_radius_px == 0) {
      o.u = cell_form(s.cell);
      o.F = [L, phi_c, fading_sd](double f) { return (1.0 - phi_c * (1.0 - L.a(f))) / fading_sd; };
      if (blurred()) o.extra_eta_var = position_noise(g, s, [&](double A) { return (1.0 - phi_c * std::min(A, 1.0)) / fading_sd; });
    } else {
      double residual = 0.0;
      o.u = share_form(g, test_weights(s), residual);
      o.F = [phi_c, fading_sd](double A) { return (1.0 - phi_c * std::clamp(A, 0.0, 1.0)) / fading_sd; };
      o.extra_eta_var = phi_c * phi_c * residual / (fading_sd * fading_sd);
    }
    return o;
  }
  // Brightness: ln(B_i / B_j) = ln(L_i / L_j) + ln(phi_i / phi_j) - rho ln10 (r_i^2 - r_j^2)
  //             + ln A_i - ln A_j;  P(test brighter) = Phi(. / w).
  const glm::dvec2 j_xy = xy(s.reference_cell);
  const double r_j = glm::length(j_xy);
  const double phi_j = std::max(1e-6, pupil_share(beam_mm_, pupil_.mean, r_j));
  const double known = std::log(s.luminance_rel / s.reference_luminance_rel) + std::log(phi_c / phi_j);
  const LinearForm ref = cell_form(s.reference_cell);
  const double m_j = g.moments(ref).first;
  const double cj = link_.d_neg_log_share(m_j);
  o.zeta.terms.emplace_back(rho_index_, -kLn10 * (r_c * r_c - r_j * r_j) / weber);
  for (const auto& [n, w] : ref.terms) o.zeta.terms.emplace_back(n, cj * w / weber);
  o.zeta.offset = (known - link_.log_share(m_j) - cj * m_j) / weber;
  // A clipped test loses the match, a clipped reference wins it for the test.
  std::tie(o.forced_no, o.forced_yes) = clip_shares(s);
  if (s.dot_radius_px == 0) {
    o.u = cell_form(s.cell);
    o.F = [L, weber](double f) { return L.log_share(f) / weber; };
    if (blurred()) o.extra_eta_var = position_noise(g, s, [&](double A) { return std::log(std::clamp(A, 1e-4, 1.0)) / weber; });
  } else {
    double residual = 0.0;
    o.u = share_form(g, test_weights(s), residual);
    o.F = [weber](double A) { return std::log(std::clamp(A, 1e-4, 1.0)) / weber; };
    const double A0 = std::clamp(g.moments(o.u).first, 0.05, 1.0);
    o.extra_eta_var = residual / (weber * weber * A0 * A0);
  }
  return o;
}

BayesLensModel::OwnEvidence BayesLensModel::own_match_evidence(const Stimulus& s, bool yes) const {
  if (s.task != Task::kBrightness || s.dot_radius_px != 0 || fields_.empty()) return {};
  // eta = ln A_test / w + zeta (observation() above), zeta holding
  // -ln A_ref / w linearised at the reference's mean m_j: its mean part is
  // -log_share(m_j) / w. A beam's share A is 1 when clear and 1 - criterion
  // at the criterion; the other beam stays at its mean. zeta's spread widens
  // the probit as it does in the update.
  const GaussianField& g = fields_.front();
  const BinaryObservation o = observation(g, s, yes);
  const auto [mean_zeta, var_zeta] = g.moments(o.zeta);
  const double w = BayesPopulation::weber();
  const double mean_test = o.F(g.moments(o.u).first);                               // ln A_test / w at its mean
  const double mean_ref = -link_.log_share(g.moments(cell_form(s.reference_cell)).first) / w;  // -ln A_ref / w
  const double rest = mean_zeta - mean_ref;                                           // rho and the known terms
  const double scale = std::sqrt(1.0 + var_zeta);
  const double lapse = BayesPopulation::kLapse;
  // ln P(answer | eta_clear) - ln P(answer | eta_criterion), for either answer.
  const double free = 1.0 - o.forced_yes - o.forced_no;
  auto ratio = [&](double eta_clear, double eta_crit, bool answer) {
    auto p = [&](double eta) {
      const double p_yes = 0.5 * lapse + (1.0 - lapse) * (o.forced_yes + free * std_normal_cdf(eta / scale));
      return answer ? p_yes : 1.0 - p_yes;
    };
    return std::log(p(eta_clear)) - std::log(p(eta_crit));
  };
  const double crit = std::log(1.0 - opacity_criterion_) / w;
  const double test_clear = rest + mean_ref, ref_clear = mean_test + rest;
  OwnEvidence out;
  out.test_nats = ratio(test_clear, test_clear + crit, yes);
  out.reference_nats = ratio(ref_clear, ref_clear - crit, yes);
  out.test_counts = std::abs(out.test_nats - ratio(test_clear, test_clear + crit, !yes)) >= kOwnEvidenceSwingNats;
  out.reference_counts = std::abs(out.reference_nats - ratio(ref_clear, ref_clear - crit, !yes)) >= kOwnEvidenceSwingNats;
  return out;
}

UniformLensQuestion BayesLensModel::uniform_question(const Stimulus& s) const {
  UniformLensQuestion q;
  const glm::dvec2 c_xy = xy(s.cell);
  const double r_c = glm::length(c_xy);
  const double phi_c = test_phi(s);
  q.scan = s.task == Task::kScan;
  q.phi = phi_c;
  // The forced answers of a clipped beam, as in observation().
  if (q.scan) q.forced_yes = clip_shares(s).first;
  if (!q.scan) {
    std::tie(q.forced_no, q.forced_yes) = clip_shares(s);
    const glm::dvec2 j_xy = xy(s.reference_cell);
    const double r_j = glm::length(j_xy);
    const double phi_j = std::max(1e-6, pupil_share(beam_mm_, pupil_.mean, r_j));
    q.log_known_ratio = std::log(s.luminance_rel / s.reference_luminance_rel) + std::log(phi_c / phi_j);
    q.r2_difference_mm2 = r_c * r_c - r_j * r_j;
  }
  return q;
}

NodeStats BayesLensModel::node_stats_averaged() const {
  const std::vector<double> w = field_weights();
  NodeStats s;
  const int n = lattice_.size();
  for (auto* vec : {&s.m, &s.v, &s.ea, &s.dea, &s.va, &s.p, &s.dp}) vec->assign(n, 0.0);
  std::vector<double> e2(n, 0.0);
  for (std::size_t k = 0; k < fields_.size(); ++k) {
    if (w[k] < 1e-9) continue;
    const NodeStats one = node_stats(fields_[k]);
    for (int a = 0; a < n; ++a) {
      s.m[a] += w[k] * one.m[a], s.v[a] += w[k] * one.v[a];
      s.ea[a] += w[k] * one.ea[a], s.dea[a] += w[k] * one.dea[a];
      e2[a] += w[k] * (one.va[a] + one.ea[a] * one.ea[a]);
      s.p[a] += w[k] * one.p[a], s.dp[a] += w[k] * one.dp[a];
    }
  }
  for (int a = 0; a < n; ++a) s.va[a] = std::max(0.0, e2[a] - s.ea[a] * s.ea[a]);
  return s;
}

NodeStats BayesLensModel::node_stats(const GaussianField& g) const {
  NodeStats s;
  const int n = lattice_.size();
  for (auto* vec : {&s.m, &s.v, &s.ea, &s.dea, &s.va, &s.p, &s.dp}) vec->resize(n);
  for (int k = 0; k < n; ++k) {
    const double m = g.mean()[k], v = std::max(1e-12, g.covariance()(k, k));
    s.m[k] = m, s.v[k] = v;
    s.ea[k] = link_.mean_a(m, v);
    s.dea[k] = link_.d_mean_a(m, v);
    s.va[k] = link_.var_a(m, v);
    const double h = (m - f_crit_) / std::sqrt(v);
    s.p[k] = std_normal_cdf(h);
    s.dp[k] = std_normal_pdf(h) / std::sqrt(v);
  }
  return s;
}

}  // namespace catra
