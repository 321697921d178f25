// The posterior and planner of strategy `bayes`; the model and the score are
// described in bayes_strategy.h, the update in planner/gaussian_field.h.
#include "engine/procedures/bayes_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include <boost/math/constants/constants.hpp>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/special_functions/owens_t.hpp>
#include <glm/geometric.hpp>

#include "engine/core/rng.h"
#include "engine/optics/geometry.h"
#include "engine/procedures/uniform_lens_hypothesis.h"
#include "planner/gaussian_field.h"

namespace catra {

namespace {

using planner::BinaryObservation;
using planner::GaussianField;
using planner::LinearForm;
using planner::std_normal_cdf;
using planner::std_normal_pdf;

// Population values the likelihood assumes (eye-model.md 6; cohort spreads,
// studies/cohort.cpp). The person's fading threshold theta is inferred (a
// latent dimension of every field and a grid axis of the uniform-lens
// hypotheses) with the cohort's N(0.3, 0.05^2) as its prior: it is what ties
// a scan answer to an absolute attenuation, and a person two SDs from the
// mean otherwise moves a uniform cataract's level by several posterior SDs.
// The fading SD and the Weber fraction keep their population values with
// their person-to-person CV of 0.3 folded in (they scale the likelihood's
// noise, not its centre).
constexpr double kLapse = 0.04;
constexpr double kFadingThresholdMean = 0.3;
constexpr double kFadingThresholdSd = 0.05;
const double kFadingSd = 0.08 * std::sqrt(1.0 + 0.3 * 0.3);
const double kWeber = 0.08 * std::sqrt(1.0 + 0.3 * 0.3);
constexpr double kRhoMean = 0.05;
constexpr double kRhoSd = 0.01;
constexpr double kResponseTimeS = 1.2;
constexpr double kFoveaRadiusDeg = 2.5;
const double kLn10 = std::log(10.0);
// Prior probabilities of the hypotheses: no opacity (H0) against some (H1
// local opacities, H2 a uniform cataract) even, as a screening device should
// start; H2 a fifth of the cataracts (twice the cohorts' share of uniform
// cataracts: the diffuse nuclear ones look much the same to a scan).
constexpr double kPriorH0 = 0.5;
constexpr double kPriorH1 = 0.4;
constexpr double kPriorH2 = 0.1;
// A QUEST+ trial of a PSF or contrast measurement takes about this share of
// its parameter's variance (measured on the quest grids: 6-10 trials bring the
// SD to a third).
constexpr double kQuestShrink = 0.3;
constexpr int kMaxFieldResponses = 4000;
// The smallest opacity the "nothing left unfound" rule protects, in cells:
// the miss-rate definition (connected opaque regions of 3 cells or
// more; on the phone 0.06 mm^2, a 0.25 mm spot).
constexpr double kMinOpacityCells = 3.0;
// A session may end "done" only when P(an opacity of kMinOpacityCells lies
// where the maps say clear) is below this.
constexpr double kMaxMissProbability = 0.05;
// Once an opacity is believed present, nothing is worth asking below one
// cell's worth of uncertainty every 50 s of the person's time.
constexpr double kMinScorePerSDecided = 0.02;
// The most latent nodes of a field (the constructor widens the node stride
// to keep under it): what keeps the planner's p95 under 20 ms at every pupil
// (catra_bayes_bench; its maximum is an answer with the miss rule's Monte
// Carlo, 73 ms at 804 nodes).
constexpr double kMaxNodes = 1300.0;
// Answers without progress after which the miss rule gives up (plan()).
constexpr int kMissStallAnswers = 250;

double inv_normal(double p) { return boost::math::quantile(boost::math::normal(), p); }

struct Link {
  bool probit = true;
  double a(double f) const { return probit ? std_normal_cdf(f) : std::clamp(f, 0.0, 0.995); }
  // ln A = ln(1 - a).
  double log_share(double f) const {
    return probit ? planner::log_std_normal_cdf(-f) : std::log(1.0 - std::clamp(f, 0.0, 0.995));
  }
  // d(-ln A)/df at f.
  double d_neg_log_share(double f) const {
    if (probit) return std_normal_pdf(f) / std::max(std_normal_cdf(-f), 1e-300);
    return (f > 0.0 && f < 0.995) ? 1.0 / (1.0 - f) : 0.0;
  }
  double mean_a(double m, double v) const { return probit ? std_normal_cdf(m / std::sqrt(1.0 + v)) : std::clamp(m, 0.0, 1.0); }
  // dE[a]/dm, which by Stein's lemma is also E[a'(f)] (statistical linearisation).
  double d_mean_a(double m, double v) const {
    if (!probit) return 1.0;
    const double s = std::sqrt(1.0 + v);
    return std_normal_pdf(m / s) / s;
  }
  double var_a(double m, double v) const {
    if (!probit) return v;
    // E[Phi(f)^2] = Phi2(h, h; r), h = m / sqrt(1 + v), r = v / (1 + v)
    // = Phi(h) - 2 T(h, sqrt((1 - r) / (1 + r))) (Owen 1956).
    const double h = m / std::sqrt(1.0 + v);
    const double r = v / (1.0 + v);
    const double e2 = std_normal_cdf(h) - 2.0 * boost::math::owens_t(h, std::sqrt((1.0 - r) / (1.0 + r)));
    const double e = std_normal_cdf(h);
    return std::max(0.0, e2 - e * e);
  }
};

struct Candidate {
  Stimulus stimulus;
  double score = 0.0;
  enum Kind { kField, kPsf, kContrastCell, kContrastC0 } kind = kField;
};

}  // namespace

struct BayesModel::Impl {
  Prototype proto;
  SessionOptions opts;
  Estimate pupil;
  const MeasurementMethod* quest = nullptr;
  double pitch = 0.0, beam = 0.0;
  int stride = 1;
  Link link;
  planner::Update update_method = planner::Update::kQuadrature;
  double f_crit = 0.0;

  // Lattice of latent nodes (cells with i, j multiples of stride).
  std::vector<Cell> nodes;
  std::vector<glm::dvec2> node_xy;
  std::vector<bool> node_inside;  // centre inside the estimated pupil
  // Inside and within one node of a test cell's reach: where the miss rule
  // looks. The rim beyond (the pupil's 2-SD band) is never probed by a beam
  // wholly inside the pupil; its cells keep the prior's SD in the maps.
  std::vector<bool> node_reachable;
  std::map<Cell, int> node_index;
  std::vector<std::vector<int>> neighbours;  // 4-neighbours on the node lattice
  int rho_index = 0;
  int theta_index = 0;  // the person's fading threshold
  double cells_per_node = 1.0;

  std::vector<Cell> tests;          // cells a beam may probe (footprint inside the pupil, node-aligned)

  std::vector<GaussianField> fields;

  // H0 (haze below the criterion) and H2 (uniform cataract), exact grids.
  std::optional<UniformLensHypothesis> h0, h2;

  // PSF and contrast (dual LCD).
  std::map<Cell, std::unique_ptr<PsfMeasure>> psf;
  std::map<Cell, int> psf_trials;
  std::map<Cell, std::unique_ptr<ContrastMeasure>> contrast;
  std::unique_ptr<ContrastMeasure> c0;
  std::optional<Cell> c0_cell;
  std::set<Cell> halo_wide;
  Candidate::Kind last_kind = Candidate::kField;
  bool trace = false;  // CATRA_BAYES_TRACE set: one line per question on stderr
  bool trace_risk = false;  // CATRA_BAYES_TRACE=2: also the nodes of highest miss risk at each check
  int field_trials = 0;
  // The last "nothing left unfound" check (plan()): at which answer, and its P.


  bool wants(MapKind k) const { return opts.maps.count(k) > 0; }
  glm::dvec2 xy(Cell c) const { return lens_from_pixel_mm(proto, c); }

  // Field weights for model averaging over the length scales: their
  // posterior under an even prior (the evidence ratio).
  std::vector<double> field_weights() const {
    double mx = -std::numeric_limits<double>::infinity();
    for (const auto& f : fields) mx = std::max(mx, f.log_evidence());
    std::vector<double> w;
    double s = 0.0;
    for (const auto& f : fields) s += w.emplace_back(std::exp(f.log_evidence() - mx));
    for (double& x : w) x /= s;
    return w;
  }
  double log_evidence_h1() const {
    double mx = -std::numeric_limits<double>::infinity();
    for (const auto& f : fields) mx = std::max(mx, f.log_evidence());
    double s = 0.0;
    for (const auto& f : fields) s += std::exp(f.log_evidence() - mx);
    return mx + std::log(s / fields.size());
  }
  // Posterior probabilities of H0, H1, H2.
  struct ModelProbs {
    double h0 = 0.0, h1 = 0.0, h2 = 0.0;
  };
  ModelProbs model_probs() const {
    const double l0 = std::log(kPriorH0) + h0->log_evidence();
    const double l1 = std::log(kPriorH1) + log_evidence_h1();
    const double l2 = std::log(kPriorH2) + h2->log_evidence();
    const double mx = std::max({l0, l1, l2});
    ModelProbs p{std::exp(l0 - mx), std::exp(l1 - mx), std::exp(l2 - mx)};
    const double s = p.h0 + p.h1 + p.h2;
    p.h0 /= s, p.h1 /= s, p.h2 /= s;
    return p;
  }
  // Mean and variance of a cell's attenuation mixed over H0, H1 (its
  // length-scale average e1, v1) and H2 (law of total variance).
  std::pair<double, double> mixture(const ModelProbs& pr, double e1, double v1, const UniformLensHypothesis::Summary& u0,
                                    const UniformLensHypothesis::Summary& u2) const {
    const double mean = pr.h1 * e1 + pr.h0 * u0.a_mean + pr.h2 * u2.a_mean;
    const double second = pr.h1 * (v1 + e1 * e1) + pr.h0 * (u0.a_var + u0.a_mean * u0.a_mean) +
                          pr.h2 * (u2.a_var + u2.a_mean * u2.a_mean);
    return {mean, std::max(0.0, second - mean * mean)};
  }

  // Bilinear form of a cell's latent value over the nodes.
  LinearForm cell_form(Cell c) const {
    LinearForm f;
    const int i0 = static_cast<int>(std::floor(static_cast<double>(c.i) / stride)) * stride;
    const int j0 = static_cast<int>(std::floor(static_cast<double>(c.j) / stride)) * stride;
    const double fx = static_cast<double>(c.i - i0) / stride, fy = static_cast<double>(c.j - j0) / stride;
    double total = 0.0;
    for (int b = 0; b < 2; ++b) {
      for (int a = 0; a < 2; ++a) {
        const double w = (a ? fx : 1.0 - fx) * (b ? fy : 1.0 - fy);
        auto it = node_index.find(Cell{i0 + a * stride, j0 + b * stride});
        if (w > 1e-12 && it != node_index.end()) {
          f.terms.emplace_back(it->second, w);
          total += w;
        }
      }
    }
    if (total <= 1e-12) {
      // Outside the node lattice: the nearest node.
      int best = 0;
      double bd = std::numeric_limits<double>::infinity();
      for (int n = 0; n < static_cast<int>(nodes.size()); ++n) {
        const double d = glm::length(node_xy[n] - xy(c));
        if (d < bd) bd = d, best = n;
      }
      f.terms = {{best, 1.0}};
      return f;
    }
    for (auto& t : f.terms) t.second /= total;
    return f;
  }

  // The footprint-mean share A of a wide dot, statistically linearised
  // under field g: A = mean over the footprint's nodes of (1 - a(f_n)). The
  // coefficients E[a'(f_n)] give Cov(A, f) exactly (Stein's lemma); the
  // variance of A they imply falls short of its own, approximated by
  // sum_nm w_n w_m sd(a_n) sd(a_m) corr(f_n, f_m); the shortfall is returned
  // in `residual_var` and enters the likelihood as noise.
  LinearForm wide_share_form(const GaussianField& g, glm::dvec2 centre, double radius_mm, double& residual_var) const {
    std::vector<int> in;
    for (int n = 0; n < static_cast<int>(nodes.size()); ++n) {
      if (glm::length(node_xy[n] - centre) <= radius_mm) in.push_back(n);
    }
    if (in.empty()) in.push_back(cell_form(pixel_from_lens(proto, centre)).terms.front().first);
    LinearForm f;
    const double w = 1.0 / in.size();
    std::vector<double> slope(in.size()), sd_a(in.size()), sd_f(in.size());
    for (std::size_t k = 0; k < in.size(); ++k) {
      const int n = in[k];
      const double m = g.mean()[n], v = std::max(1e-12, g.covariance()(n, n));
      slope[k] = link.d_mean_a(m, v);
      sd_a[k] = std::sqrt(link.var_a(m, v));
      sd_f[k] = std::sqrt(v);
      f.terms.emplace_back(n, -w * slope[k]);
      f.offset += w * (1.0 - link.mean_a(m, v)) + w * slope[k] * m;
    }
    double var_true = 0.0, var_lin = 0.0;
    for (std::size_t a = 0; a < in.size(); ++a) {
      for (std::size_t b = 0; b < in.size(); ++b) {
        const double c = g.covariance()(in[a], in[b]);
        var_true += sd_a[a] * sd_a[b] * c / (sd_f[a] * sd_f[b]);
        var_lin += slope[a] * slope[b] * c;
      }
    }
    residual_var = std::max(0.0, w * w * (var_true - var_lin));
    return f;
  }

  // The likelihood of one scan or brightness answer under field g.
  BinaryObservation observation(const GaussianField& g, const Stimulus& s, bool yes) const {
    BinaryObservation o;
    o.lapse = kLapse;
    o.yes = yes;
    const glm::dvec2 c_xy = xy(s.cell);
    const double r_c = glm::length(c_xy);
    const double r_f = beam_radius_mm(proto, s.dot_radius_px);
    const double phi_c = std::max(1e-6, pupil_share(r_f, pupil.mean, r_c));
    const Link L = link;
    if (s.task == Task::kScan) {
      // eye-model.md 6, scan: delta = 1 - phi A; P(faded) = Phi((delta - theta) / sd).
      // theta, the person's threshold, enters linearly: zeta = -theta / sd.
      o.zeta.terms.emplace_back(theta_index, -1.0 / kFadingSd);
      if (s.dot_radius_px == 0) {
        o.u = cell_form(s.cell);
        o.F = [L, phi_c](double f) { return (1.0 - phi_c * (1.0 - L.a(f))) / kFadingSd; };
      } else {
        double residual = 0.0;
        o.u = wide_share_form(g, c_xy, r_f, residual);
        o.F = [phi_c](double A) { return (1.0 - phi_c * std::clamp(A, 0.0, 1.0)) / kFadingSd; };
        o.extra_eta_var = phi_c * phi_c * residual / (kFadingSd * kFadingSd);
      }
      return o;
    }
    // Brightness: ln(B_i / B_j) = ln(L_i / L_j) + ln(phi_i / phi_j) - rho ln10 (r_i^2 - r_j^2)
    //             + ln A_i - ln A_j;  P(test brighter) = Phi(. / w).
    const glm::dvec2 j_xy = xy(s.reference_cell);
    const double r_j = glm::length(j_xy);
    const double phi_j = std::max(1e-6, pupil_share(beam, pupil.mean, r_j));
    const double known = std::log(s.luminance_rel / s.reference_luminance_rel) + std::log(phi_c / phi_j);
    const LinearForm ref = cell_form(s.reference_cell);
    const double m_j = g.moments(ref).first;
    const double cj = link.d_neg_log_share(m_j);
    o.zeta.terms.emplace_back(rho_index, -kLn10 * (r_c * r_c - r_j * r_j) / kWeber);
    for (const auto& [n, w] : ref.terms) o.zeta.terms.emplace_back(n, cj * w / kWeber);
    o.zeta.offset = (known - link.log_share(m_j) - cj * m_j) / kWeber;
    if (s.dot_radius_px == 0) {
      o.u = cell_form(s.cell);
      o.F = [L](double f) { return L.log_share(f) / kWeber; };
    } else {
      double residual = 0.0;
      o.u = wide_share_form(g, c_xy, r_f, residual);
      o.F = [](double A) { return std::log(std::clamp(A, 1e-4, 1.0)) / kWeber; };
      const double A0 = std::clamp(g.moments(o.u).first, 0.05, 1.0);
      o.extra_eta_var = residual / (kWeber * kWeber * A0 * A0);
    }
    return o;
  }

  // The geometry of a scan or brightness answer for the uniform-lens hypotheses.
  UniformLensQuestion uniform_question(const Stimulus& s) const {
    UniformLensQuestion q;
    const glm::dvec2 c_xy = xy(s.cell);
    const double r_c = glm::length(c_xy);
    const double r_f = beam_radius_mm(proto, s.dot_radius_px);
    const double phi_c = std::max(1e-6, pupil_share(r_f, pupil.mean, r_c));
    q.scan = s.task == Task::kScan;
    q.phi = phi_c;
    if (!q.scan) {
      const glm::dvec2 j_xy = xy(s.reference_cell);
      const double r_j = glm::length(j_xy);
      const double phi_j = std::max(1e-6, pupil_share(beam, pupil.mean, r_j));
      q.log_known_ratio = std::log(s.luminance_rel / s.reference_luminance_rel) + std::log(phi_c / phi_j);
      q.r2_difference_mm2 = r_c * r_c - r_j * r_j;
    }
    return q;
  }

  // Two probabilities under H1 from the same 256 draws of each field's
  // belief over the nodes inside the pupil (Cholesky; the same standard
  // normals, drawn once from the session's seed, at every check, so
  // deterministic):
  //  - p_exists: some node has a >= crit (cataract_present under H1);
  //  - p_missed: the draw has an opacity (a 4-connected set of nodes above
  //    crit) of at least kMinOpacityCells cells none of whose nodes the map
  //    calls opaque (`called_opaque`), i.e. the maps would leave a
  //    cohort-sized opacity unfound: the miss rate, per draw. An
  //    opacity the maps found but whose edge is uncertain is not a miss.
  // Averaged over the length scales with equal weight, not by their
  // evidence: a short-range field keeps doubt where no beam has been, which
  // the smooth field of highest evidence forgets (measured: a healthy
  // verdict weighted by evidence missed the thin peripheral spokes of
  // e3-cortical after 72 answers). The price is longer healthy sessions.
  //  - miss_risk: per node, the share of draws in which it lies in such an
  //    unfound opacity (where the planner should look next).
  struct Exceedance {
    double p_exists = 0.0, p_missed = 0.0;
    std::vector<double> miss_risk;
  };
  // Standard normals of the Monte Carlo: one row per inside node, 256 draws.
  Eigen::MatrixXd mc_normals;
  Eigen::MatrixXf mc_normals_f;  // the same in single precision
  Exceedance exceedance_h1(const std::vector<bool>& called_opaque) const {
    Exceedance e;
    e.miss_risk.assign(nodes.size(), 0.0);
    for (const auto& g : fields) {
      const Exceedance one = exceedance(g, called_opaque);
      e.p_exists += one.p_exists / fields.size();
      e.p_missed += one.p_missed / fields.size();
      for (std::size_t n = 0; n < nodes.size(); ++n) e.miss_risk[n] += one.miss_risk[n] / fields.size();
    }
    return e;
  }
  // p_exists does not depend on which nodes are called opaque, and the draws
  // use the same normals at every check: when plan() has just run the check
  // on these fields, its value is this one exactly.
  double p_exists_h1() const {
    if (exceedance_at >= 0 && exceedance_at == field_trials) return exceedance_now.p_exists;
    return exceedance_h1(std::vector<bool>(nodes.size(), true)).p_exists;
  }
  // The Monte Carlo's matrices, kept from check to check: a fresh 3.6 MB
  // matrix is fresh pages from the system, and faulting them in cost more
  // than the Cholesky itself (measured on the phone at 673 inside nodes: a
  // check of the three fields 137 ms with fresh buffers, 35 ms reused).
  struct MonteCarloWorkspace {
    Eigen::MatrixXd cov;
    Eigen::MatrixXf cov_f;
    Eigen::LLT<Eigen::MatrixXf> llt_f;
    Eigen::LLT<Eigen::MatrixXd> llt;
    Eigen::MatrixXf draws_f;
    Eigen::MatrixXd draws;
    Eigen::VectorXd mean;
    std::vector<int> in;
  };
  mutable MonteCarloWorkspace mc;
  Exceedance exceedance(const GaussianField& g, const std::vector<bool>& called_opaque) const {
    std::vector<int>& in = mc.in;
    in.clear();
    for (int n = 0; n < static_cast<int>(nodes.size()); ++n) {
      if (node_inside[n]) in.push_back(n);
    }
    const int k = static_cast<int>(in.size());
    const int kDraws = static_cast<int>(mc_normals.cols());
    Eigen::MatrixXd& cov = mc.cov;
    Eigen::VectorXd& mean = mc.mean;
    cov.resize(k, k);
    mean.resize(k);
    // Column by column: Eigen stores columns contiguously.
    for (int b = 0; b < k; ++b) {
      mean[b] = g.mean()[in[b]];
      const auto col = g.covariance().col(in[b]);
      for (int a = 0; a < k; ++a) cov(a, b) = col[in[a]];
    }
    // In single precision (half the time of the Cholesky and the product,
    // the two costs left; a draw needs no more digits), in double where the
    // rounding makes the matrix lose definiteness.
    // The same standard normals at every check (drawn once, the
    // constructor): common random numbers, so that p_missed moves with the
    // answers and not with the draws (the stall rule reads its trend).
    bool single = false;
    {
      mc.cov_f = cov.cast<float>();
      mc.cov_f.diagonal().array() += 1e-6f * static_cast<float>(cov.diagonal().mean());
      mc.llt_f.compute(mc.cov_f);
      if (mc.llt_f.info() == Eigen::Success) {
        mc.draws_f.noalias() = mc.llt_f.matrixL() * mc_normals_f;
        single = true;
      } else {
        cov.diagonal().array() += 1e-9;
        mc.llt.compute(cov);
        if (mc.llt.info() != Eigen::Success) return Exceedance{1.0, 1.0, std::vector<double>(nodes.size(), 0.0)};
        mc.draws.noalias() = mc.llt.matrixL() * mc_normals;  // one triangular matrix product for all draws
      }
    }
    int hits = 0, missed = 0;
    std::vector<double> risk(nodes.size(), 0.0);
    std::vector<int> label(nodes.size()), stack, component;
    std::vector<double> draw(k);
    for (int d = 0; d < kDraws; ++d) {
      double top = -std::numeric_limits<double>::infinity();
      for (int a = 0; a < k; ++a) {
        draw[a] = (single ? static_cast<double>(mc.draws_f(a, d)) : mc.draws(a, d)) + mean[a];
        top = std::max(top, draw[a]);
      }
      hits += top >= f_crit;
      // Flood fill the excursions above crit over the inside nodes.
      std::fill(label.begin(), label.end(), 0);
      for (int a = 0; a < k; ++a) label[in[a]] = draw[a] >= f_crit && node_reachable[in[a]] ? -1 : 0;
      bool any_missed = false;
      for (int a = 0; a < k; ++a) {
        if (label[in[a]] != -1) continue;
        double cells = 0.0;
        bool found = false;
        stack.assign(1, in[a]);
        component.clear();
        label[in[a]] = 1;
        while (!stack.empty()) {
          const int n = stack.back();
          stack.pop_back();
          component.push_back(n);
          cells += cells_per_node;
          found = found || called_opaque[n];
          for (int nb : neighbours[n]) {
            if (label[nb] == -1) label[nb] = 1, stack.push_back(nb);
          }
        }
        if (!found && cells >= kMinOpacityCells) {
          any_missed = true;
          for (int n : component) risk[n] += 1.0 / kDraws;
        }
      }
      missed += any_missed;
    }
    return Exceedance{static_cast<double>(hits) / kDraws, static_cast<double>(missed) / kDraws, std::move(risk)};
  }

  // The last Monte Carlo check of the H1 fields (plan(), every 25th answer).
  int exceedance_at = -1;
  Exceedance exceedance_now;
  double p_missed = 1.0;
  // The lowest p_missed so far (by a 20% step) and the answer it came at:
  // the stall rule reads how long it has not fallen.
  double best_p_missed = 1.0;
  int best_p_missed_at = 0;

  // Per-node statistics of one field.
  struct NodeStats {
    std::vector<double> m, v, ea, dea, va, p, dp;
  };
  // The same averaged over the length scales by their posterior weights
  // (Bayesian model averaging; mixture moments for ea and va): what the
  // maps and the stopping rules read.
  NodeStats node_stats_averaged() const {
    const std::vector<double> w = field_weights();
    NodeStats s;
    const int n = static_cast<int>(nodes.size());
    for (auto* vec : {&s.m, &s.v, &s.ea, &s.dea, &s.va, &s.p, &s.dp}) vec->assign(n, 0.0);
    std::vector<double> e2(n, 0.0);
    for (std::size_t k = 0; k < fields.size(); ++k) {
      if (w[k] < 1e-9) continue;
      const NodeStats one = node_stats(fields[k]);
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
  NodeStats node_stats(const GaussianField& g) const {
    NodeStats s;
    const int n = static_cast<int>(nodes.size());
    for (auto* vec : {&s.m, &s.v, &s.ea, &s.dea, &s.va, &s.p, &s.dp}) vec->resize(n);
    for (int k = 0; k < n; ++k) {
      const double m = g.mean()[k], v = std::max(1e-12, g.covariance()(k, k));
      s.m[k] = m, s.v[k] = v;
      s.ea[k] = link.mean_a(m, v);
      s.dea[k] = link.d_mean_a(m, v);
      s.va[k] = link.var_a(m, v);
      const double h = (m - f_crit) / std::sqrt(v);
      s.p[k] = std_normal_cdf(h);
      s.dp[k] = std_normal_pdf(h) / std::sqrt(v);
    }
    return s;
  }
};

BayesModel::BayesModel(const Prototype& prototype, const SessionOptions& options, Estimate pupil_radius_mm,
                       const MeasurementMethod& quest)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.proto = prototype;
  m.opts = options;
  m.pupil = pupil_radius_mm;
  m.quest = &quest;
  m.trace = std::getenv("CATRA_BAYES_TRACE") != nullptr;
  m.trace_risk = m.trace && std::string(std::getenv("CATRA_BAYES_TRACE")) == "2";
  m.pitch = scan_pitch_mm(prototype);
  m.beam = beam_radius_mm(prototype, 0);
  // Nodes no finer than about the phone's pitch: finer lattices (the DLP's
  // 47 um) interpolate between nodes; the maps need no more.
  m.stride = std::max(1, static_cast<int>(std::ceil(0.13 / m.pitch - 1e-9)));
  // And no more than kMaxNodes nodes: a field's update is O(nodes^2) and the
  // miss rule's Cholesky O(nodes^3), so a dilated pupil (4 mm on the phone:
  // 2,600 cells; a stride-1 lattice up to about 2.6 mm) is modelled on every
  // other cell (0.28 mm, still finer than the smallest opacity the miss rule
  // protects, a 0.3 mm spoke).
  {
    const double R0 = std::max(0.3, pupil_radius_mm.mean);
    auto node_count = [&](int s) {
      const double r = R0 + 1.5 * s * m.pitch;
      return boost::math::constants::pi<double>() * r * r / (s * m.pitch * s * m.pitch);
    };
    while (node_count(m.stride) > kMaxNodes) ++m.stride;
  }
  m.cells_per_node = static_cast<double>(m.stride * m.stride);
  m.link.probit = options.bayes_prior != "stationary";
  m.update_method = options.bayes_inference == "linearised" ? planner::Update::kLinearised : planner::Update::kQuadrature;
  m.f_crit = m.link.probit ? inv_normal(options.opacity_criterion) : options.opacity_criterion;

  const double R = std::max(0.3, pupil_radius_mm.mean);
  const double margin = 1.5 * m.stride * m.pitch;
  for (const Cell& c : cells_within_radius(prototype, R + margin)) {
    if (c.i % m.stride != 0 || c.j % m.stride != 0) continue;
    m.node_index[c] = static_cast<int>(m.nodes.size());
    m.nodes.push_back(c);
    m.node_xy.push_back(m.xy(c));
    m.node_inside.push_back(glm::length(m.xy(c)) <= R);
  }
  const int M = static_cast<int>(m.nodes.size());
  m.neighbours.resize(M);
  {
    int inside = 0;
    for (int n = 0; n < M; ++n) inside += m.node_inside[n];
    constexpr int kDraws = 256;
    m.mc_normals.resize(inside, kDraws);
    Rng rng(options.seed, 0, RngComponent::kStrategy);
    for (int d = 0; d < kDraws; ++d) {
      for (int a = 0; a < inside; ++a) m.mc_normals(a, d) = rng.normal();
    }
    m.mc_normals_f = m.mc_normals.cast<float>();
  }
  for (int n = 0; n < M; ++n) {
    for (const Cell d : {Cell{m.stride, 0}, Cell{-m.stride, 0}, Cell{0, m.stride}, Cell{0, -m.stride}}) {
      auto it = m.node_index.find(Cell{m.nodes[n].i + d.i, m.nodes[n].j + d.j});
      if (it != m.node_index.end()) m.neighbours[n].push_back(it->second);
    }
  }
  m.rho_index = M;
  m.theta_index = M + 1;

  // Test cells: node-aligned, the beam inside the pupil with a two-SD margin.
  const double safe = R - 2.0 * pupil_radius_mm.sd;
  for (int n = 0; n < M; ++n) {
    if (glm::length(m.node_xy[n]) + m.beam <= safe) m.tests.push_back(m.nodes[n]);
  }
  if (m.tests.empty()) m.tests.push_back(Cell{0, 0});
  double reach_mm = 0.0;
  for (const Cell& c : m.tests) reach_mm = std::max(reach_mm, glm::length(m.xy(c)));
  reach_mm += m.stride * m.pitch + 1e-9;
  for (int n = 0; n < M; ++n) m.node_reachable.push_back(m.node_inside[n] && glm::length(m.node_xy[n]) <= reach_mm);
  // H1 prior: f = g + e, g a common offset, e Matern-3/2 with length l.
  // Sparse (probit link): 5% of the lens opaque a priori (P(a >= crit) =
  // 0.05 per cell), total SD 1.28 split 1.0 local / 0.8 common.
  // Stationary (identity link): a ~ N(0.05, 0.25^2) per cell, same split.
  const double s_local = m.link.probit ? 1.0 : 0.2;
  const double s_common = m.link.probit ? 0.8 : 0.15;
  const double total_sd = std::hypot(s_local, s_common);
  const double mu = m.link.probit ? m.f_crit - 1.645 * total_sd : 0.05;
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
    for (int a = 0; a < M; ++a) mean[a] = mu + (m.link.probit ? 0.6 : 0.05) * glm::dot(m.node_xy[a], m.node_xy[a]) / (R * R);
    mean[M] = kRhoMean;
    mean[M + 1] = kFadingThresholdMean;
    Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(M + 2, M + 2);
    for (int a = 0; a < M; ++a) {
      for (int b = a; b < M; ++b) {
        const double d = glm::length(m.node_xy[a] - m.node_xy[b]) * std::sqrt(3.0) / l;
        const double k = s_common * s_common + s_local * s_local * (1.0 + d) * std::exp(-d);
        cov(a, b) = cov(b, a) = k;
      }
    }
    cov(M, M) = kRhoSd * kRhoSd;
    cov(M + 1, M + 1) = kFadingThresholdSd * kFadingThresholdSd;
    m.fields.emplace_back(std::move(mean), std::move(cov));
  }

  // H0: haze uniform on [0, crit); H2: a uniform cataract, uniform on
  // [crit, 0.95]; rho and theta normal with their population priors.
  const UniformLensModel ulm{kLapse, kFadingSd, kWeber};
  m.h0.emplace(0.0, options.opacity_criterion, 10, kRhoMean, kRhoSd, kFadingThresholdMean, kFadingThresholdSd, ulm);
  m.h2.emplace(options.opacity_criterion, 0.95, 15, kRhoMean, kRhoSd, kFadingThresholdMean, kFadingThresholdSd, ulm);
}

BayesModel::~BayesModel() = default;


double BayesModel::p_cataract() const {
  // P(cataract_present) = P(H1) P(some cell inside the pupil opaque | H1),
  // the second by Monte Carlo over the H1 field (fixed seed: deterministic).
  // P(some cell opaque | H1) is at least the largest single cell's
  // P(opaque) (the length scales averaged by evidence, as the stopping rules
  // read it): the larger of the two is reported, so that the reported P and
  // the outcome agree with the rule that stopped the session (measured on
  // the retired screening evaluation, seed 1013: 11 of the 55 screenings
  // that stopped "present" on the single-cell bound then reported "refer"
  // from the equal-weight Monte Carlo alone).
  const Impl& m = *impl_;
  const auto pr = m.model_probs();
  const auto st = m.node_stats_averaged();
  double p_max = 0.0;
  for (std::size_t n = 0; n < m.nodes.size(); ++n) {
    if (m.node_inside[n]) p_max = std::max(p_max, st.p[n]);
  }
  return std::clamp(pr.h2 + pr.h1 * std::max(m.p_exists_h1(), p_max), 0.0, 1.0);
}

void BayesModel::tell(const Trial& trial) {
  Impl& m = *impl_;
  const Stimulus& s = trial.presented.stimulus;
  const Response& r = trial.response;
  if (s.task == Task::kScan || s.task == Task::kBrightness) {
    ++m.field_trials;
    for (auto& g : m.fields) g.update(m.observation(g, s, r.yes), m.update_method);
    const UniformLensQuestion q = m.uniform_question(s);
    m.h0->update(q, r.yes);
    m.h2->update(q, r.yes);
    return;
  }
  if (s.task == Task::kPsf) {
    auto it = m.psf.find(s.cell);
    if (it == m.psf.end()) it = m.psf.emplace(s.cell, m.quest->psf(0.3)).first;
    it->second->tell(s.model_beta, s.model_sigma_deg, r.yes, r.yes2);
    const int n = ++m.psf_trials[s.cell];
    // The width answers cannot settle beyond the fovea: a halo there keeps
    // its sigma at or past the fovea radius.
    if (n >= 6 && it->second->sigma_deg().mean >= 0.8 * kFoveaRadiusDeg) m.halo_wide.insert(s.cell);
    return;
  }
  if (s.task == Task::kContrast) {
    const bool correct = r.orientation == s.orientation;
    if (m.last_kind == Candidate::kContrastC0) {
      if (!m.c0) m.c0 = m.quest->contrast(m.opts.contrast_orientations);
      m.c0->tell(s.contrast, correct);
    } else {
      auto it = m.contrast.find(s.cell);
      if (it == m.contrast.end()) it = m.contrast.emplace(s.cell, m.quest->contrast(m.opts.contrast_orientations)).first;
      it->second->tell(s.contrast, correct);
    }
  }
}

std::optional<Stimulus> BayesModel::plan(int trial_index) {
  Impl& m = *impl_;
  // Stopping rules read the fields averaged by their evidence; questions are
  // scored under the three length scales in turn (answer n under field n mod
  // 3), so that a cell only the smooth field believes clear, by correlation
  // with its neighbours, is still asked about (measured: scoring under the
  // best field alone never probed the centre of e2-nuclear on the dual LCD
  // and declared it clear).
  const auto st = m.node_stats_averaged();
  const GaussianField& g = m.fields[m.field_trials % m.fields.size()];
  const auto sp = m.node_stats(g);
  const auto pr_models = m.model_probs();
  const auto h0 = m.h0->summary();
  const auto h2 = m.h2->summary();
  const double pi1 = pr_models.h1, pi0 = pr_models.h0, pi2 = pr_models.h2;
  const int M = static_cast<int>(m.nodes.size());
  const double t_a = m.opts.target_attenuation_sd;
  const bool want_opacity = m.wants(MapKind::kOpacity) || m.opts.screen;
  const bool want_att = m.wants(MapKind::kAttenuation) && !m.opts.screen;

  // --- Stopping rules ---
  double p_max = 0.0, e_mis = 0.0, e_opaque = 0.0, sd2_opaque = 0.0;
  int n_opaque = 0;
  std::vector<bool> called_opaque(M, false);
  for (int n = 0; n < M; ++n) {
    if (!m.node_inside[n]) continue;
    p_max = std::max(p_max, st.p[n]);
    const double pm = pi1 * st.p[n] + pi2;
    e_mis += m.cells_per_node * std::min(pm, 1.0 - pm);
    e_opaque += m.cells_per_node * pm;
    if (pm >= 0.5) {
      called_opaque[n] = true;
      sd2_opaque += m.mixture(pr_models, st.ea[n], st.va[n], h0, h2).second;
      ++n_opaque;
    }
  }
  // P(cataract) = pi2 + pi1 P(some node opaque | H1) lies between
  // pi2 + pi1 max_c p_c and pi2 + pi1; the Monte Carlo value between them is
  // needed only when the bounds do not decide.
  double p_cat = pi2 + pi1 * p_max;
  bool absent = pi1 + pi2 <= 0.05;
  // Once the field itself looks clear, the Monte Carlo P(some cell opaque | H1)
  // decides (every 25th answer: it costs a Cholesky of each field, and the
  // time to choose a question is a goal; p95 stays clear of it, and the
  // normal draws are made once, in the constructor: measured on the phone,
  // 14 ms of the 40 per field).
  if (m.field_trials % 25 == 0 && m.exceedance_at != m.field_trials) {
    m.exceedance_now = m.exceedance_h1(called_opaque);
    m.exceedance_at = m.field_trials;
    bool all_opaque = true;
    for (int n = 0; n < M; ++n) all_opaque = all_opaque && (!m.node_inside[n] || called_opaque[n]);
    m.p_missed = pi1 * m.exceedance_now.p_missed + (all_opaque ? 0.0 : pi2);
    if (m.p_missed < 0.8 * m.best_p_missed) m.best_p_missed = m.p_missed, m.best_p_missed_at = m.field_trials;
    if (m.trace_risk) {
      std::vector<std::pair<double, int>> top;
      for (int n = 0; n < M; ++n) top.emplace_back(-m.exceedance_now.miss_risk[n], n);
      std::sort(top.begin(), top.end());
      std::fprintf(stderr, "risk:");
      for (int k = 0; k < 8 && k < M; ++k) {
        const int n = top[k].second;
        std::fprintf(stderr, " (%d,%d r=%.2f risk=%.3f sd=%.2f m=%.2f)", m.nodes[n].i, m.nodes[n].j, glm::length(m.node_xy[n]), -top[k].first, std::sqrt(sp.v[n]), sp.m[n]);
      }
      std::fprintf(stderr, "\n");
    }
  }
  const bool fresh = m.exceedance_at == m.field_trials;
  if (!absent && p_cat < 0.05 && e_opaque < 3.0 && fresh) absent = pi2 + pi1 * m.exceedance_now.p_exists <= 0.05;
  if (absent) {
    stop_reason_ = m.opts.screen ? "cataract_present decided: clear" : "no opacity at 95%";
    return std::nullopt;
  }
  if (pi1 + pi2 >= 0.95 && p_cat < 0.95 && fresh) p_cat = pi2 + pi1 * m.exceedance_now.p_exists;
  if (m.opts.screen && p_cat >= 0.95) {
    stop_reason_ = "cataract_present decided: present";
    return std::nullopt;
  }
  if (m.field_trials >= kMaxFieldResponses) {
    stop_reason_ = "response cap";
    return std::nullopt;
  }
  // "Done" (targets met, nothing left worth asking) needs the maps to leave
  // no cohort-sized opacity unfound at 95% (kMaxMissProbability), from the
  // answers: checked by Monte Carlo every 25th answer once the other rules
  // would stop.
  // (The Monte Carlo above, refreshed every 25th answer.)
  const bool miss_blocks = m.exceedance_at < 0 || m.p_missed > kMaxMissProbability;
  auto nothing_unfound = [&]() { return !miss_blocks; };

  // Clear, trusted reference cells: the lowest upper bound of attenuation.
  std::vector<std::pair<double, Cell>> refs;
  for (const Cell& c : m.tests) {
    const int n = m.node_index.at(c);
    refs.emplace_back(st.ea[n] + 2.0 * std::sqrt(st.va[n]), c);
  }
  std::sort(refs.begin(), refs.end());
  if (refs.size() > 6) refs.resize(6);

  // --- Node weights of the look-ahead (bayes_strategy.h) ---
  // Targets of the maps (the PSF and contrast ones are checked below).
  bool targets_met = !m.opts.screen;
  if (!m.opts.screen) {
    if (want_opacity && e_mis > std::max(1.0, m.opts.target_misclassified_share * e_opaque)) targets_met = false;
    if (want_att && n_opaque > 0 && std::sqrt(sd2_opaque / n_opaque) > t_a) targets_met = false;
  }
  // Search mode: the maps meet their targets but might still leave an
  // opacity unfound; only finding it is worth asking about (measured on the
  // default eye: with the map terms kept, the answers went on refining the
  // nuclear opacity's attenuation, far below its target, and the session took
  // 1,137 answers).
  const bool search_only = targets_met && miss_blocks && m.exceedance_at >= 0;
  Eigen::VectorXd w = Eigen::VectorXd::Zero(g.size());
  double between = 0.0;  // weight of Var(pi1)
  for (int n = 0; n < M; ++n) {
    if (!m.node_inside[n]) continue;
    double wn = 0.0;
    if (want_opacity) {
      wn += 4.0 * sp.dp[n] * sp.dp[n];
      between += m.cells_per_node * 4.0 * sp.p[n] * sp.p[n];
    }
    if (want_att) {
      wn += sp.dea[n] * sp.dea[n] / (t_a * t_a);
      between += m.cells_per_node * std::pow(sp.ea[n] - h0.a_mean, 2) / (t_a * t_a);
    }
    // Where the maps might leave an opacity unfound: resolving a node in
    // such a draw's excursion is worth a coin-flip cell of opacity per unit
    // of its risk (weight per unit of Var(f_n) reduced).
    if (search_only) wn = 0.0;
    if (miss_blocks && m.exceedance_at >= 0) wn += 4.0 * m.exceedance_now.miss_risk[n] / sp.v[n];
    w[n] = m.cells_per_node * wn;
  }
  if (search_only) between = 0.0;
  // Screening: the decision itself is what is uncertain. Var(cataract_present)
  // is weighed as much as the whole map (one unit per cell), or questions
  // that only tell H0 from H1 look worth nothing while every cell's own
  // P(opaque) is small.
  if (m.opts.screen) {
    int inside = 0;
    for (int n = 0; n < M; ++n) inside += m.node_inside[n];
    between = std::max(between, 4.0 * m.cells_per_node * inside);
  }

  Candidate best;
  best.score = -1.0;
  auto consider_field = [&](Stimulus s) {
    const BinaryObservation o = m.observation(g, s, true);
    const planner::Prediction pr = g.predict(o);
    // Expected reduction within H1, through the covariance.
    Eigen::VectorXd sa = Eigen::VectorXd::Zero(g.size());
    for (const auto& [i, c] : o.u.terms) sa.noalias() += c * g.covariance().col(i);
    const double gain_h1 = pr.gain_factor() * sa.cwiseProduct(sa).dot(w);
    // Between the models: the expected change of P(not H0) (H1 and H2 as one).
    const UniformLensQuestion q = m.uniform_question(s);
    const double p0 = m.h0->predictive_p_yes(q);
    const double p_rest = (pi1 * pr.p_yes + pi2 * m.h2->predictive_p_yes(q)) / std::max(1e-12, pi1 + pi2);
    const double pi_rest = pi1 + pi2;
    const double py = pi_rest * p_rest + pi0 * p0;
    double dvar = 0.0;
    if (py > 1e-12 && py < 1.0 - 1e-12) {
      const double post1 = pi_rest * p_rest / py, post0 = pi_rest * (1.0 - p_rest) / (1.0 - py);
      dvar = py * std::pow(post1 - pi_rest, 2) + (1.0 - py) * std::pow(post0 - pi_rest, 2);
    }
    const double gain = pi1 * gain_h1 + between * dvar;
    const double time = s.task == Task::kScan ? py * kResponseTimeS + (1.0 - py) * s.dwell_s : kResponseTimeS;
    const double score = gain / time;
    if (score > best.score) {
      best.score = score;
      best.stimulus = s;
      best.kind = Candidate::kField;
    }
  };
  auto reference_for = [&](Cell t) {
    const double rt2 = glm::dot(m.xy(t), m.xy(t));
    Cell out = refs.front().second;
    double bestv = std::numeric_limits<double>::infinity();
    for (const auto& [upper, c] : refs) {
      if (c == t) continue;
      const double v = upper + kLn10 * kRhoSd * std::abs(rt2 - glm::dot(m.xy(c), m.xy(c)));
      if (v < bestv) bestv = v, out = c;
    }
    return out;
  };
  auto brightness = [&](Cell t, int k, Cell ref, double log_ratio) {
    // log_ratio = ln(L_test / L_ref), the brighter dot at full white.
    const double lo = std::log(1.0 / m.proto.contrast_ratio);
    log_ratio = std::clamp(log_ratio, lo, -lo);
    Stimulus s;
    s.task = Task::kBrightness;
    s.cell = t;
    s.dot_radius_px = k;
    s.reference_cell = ref;
    s.luminance_rel = log_ratio >= 0.0 ? 1.0 : std::exp(log_ratio);
    s.reference_luminance_rel = log_ratio >= 0.0 ? std::exp(-log_ratio) : 1.0;
    return s;
  };
  auto consider_brightness = [&](Cell t, int k) {
    if (refs.size() < 2 && refs.front().second == t) return;
    const Cell ref = reference_for(t);
    if (ref == t) return;
    // The level that puts the test at its predictive median, and the one at
    // the opacity criterion.
    Stimulus probe = brightness(t, k, ref, 0.0);
    const BinaryObservation o = m.observation(g, probe, true);
    const double mu_u = g.moments(o.u).first;
    const double eta_at_zero = o.F(mu_u) + g.moments(o.zeta).first;
    consider_field(brightness(t, k, ref, -eta_at_zero * kWeber));
    const double eta_crit = std::log(1.0 - m.opts.opacity_criterion) / kWeber + (eta_at_zero - o.F(mu_u));
    consider_field(brightness(t, k, ref, -eta_crit * kWeber));
  };

  for (const Cell& t : m.tests) {
    Stimulus s;
    s.task = Task::kScan;
    s.cell = t;
    s.dwell_s = m.opts.scan_dwell_s;
    consider_field(s);
    consider_brightness(t, 0);
  }
  // Wide dots (eye-model.md 4) are not offered: their answers are told
  // (a human session may use them) through the statistically linearised
  // footprint mean, but measured on the example eyes that likelihood is too
  // weak to localise what a faded wide dot found, and planning with them
  // ended e2-nuclear "clear" after 36 answers.

  // --- PSF and contrast (prototypes with a programmable near layer) ---
  const bool want_psf = m.wants(MapKind::kPsf) && !m.opts.screen;
  const bool want_contrast = m.wants(MapKind::kContrast) && !m.opts.screen;
  if (want_psf || want_contrast) {
    const Cell clear = refs.front().second;
    int clear_cells = 0;
    for (int n = 0; n < M; ++n) clear_cells += m.node_inside[n] && !called_opaque[n];
    auto offer = [&](double gain, Candidate::Kind kind, Stimulus s) {
      const double score = gain / kResponseTimeS;
      if (score > best.score) best = Candidate{s, score, kind};
    };
    for (const Cell& t : m.tests) {
      const int n = m.node_index.at(t);
      const double pm = pi1 * st.p[n] + pi2;
      if (pm < 0.5) continue;
      // A measurement that has reached its own QUEST+ stopping rule
      // (target SD or 40 trials) is not offered again.
      if (want_psf && !m.halo_wide.count(t) && !(m.psf.count(t) && m.psf.at(t)->done())) {
        auto it = m.psf.find(t);
        if (it == m.psf.end()) it = m.psf.emplace(t, m.quest->psf(std::clamp(st.ea[n], 0.05, 0.95))).first;
        const PsfMeasure& pm_ = *it->second;
        const double vb = std::pow(pm_.beta().sd / m.opts.target_beta_sd, 2);
        const double sl = pm_.sigma_deg().sd / std::max(1e-6, pm_.sigma_deg().mean);
        const double vs = std::pow(sl / m.opts.target_log_sigma_sd, 2);
        if (pm_.beta().sd > m.opts.target_beta_sd || sl > m.opts.target_log_sigma_sd) targets_met = false;
        Stimulus s;
        s.task = Task::kPsf;
        s.cell = t;
        s.reference_cell = clear;
        s.model_beta = pm_.model_beta();
        s.model_sigma_deg = pm_.model_sigma_deg();
        offer(pm * kQuestShrink * (vb + vs), Candidate::kPsf, s);
      }
      if ((want_contrast || want_psf) && m.halo_wide.count(t) && !(m.contrast.count(t) && m.contrast.at(t)->done())) {
        auto it = m.contrast.find(t);
        if (it == m.contrast.end()) it = m.contrast.emplace(t, m.quest->contrast(m.opts.contrast_orientations)).first;
        const Estimate c = it->second->threshold();
        if (c.sd > m.opts.target_contrast_sd) targets_met = false;
        Stimulus s;
        s.task = Task::kContrast;
        s.cell = t;
        s.contrast = it->second->contrast();
        offer(pm * kQuestShrink * std::pow(c.sd / m.opts.target_contrast_sd, 2), Candidate::kContrastCell, s);
      }
    }
    if ((want_contrast || !m.halo_wide.empty()) && !(m.c0 && m.c0->done())) {
      if (!m.c0) m.c0 = m.quest->contrast(m.opts.contrast_orientations);
      if (!m.c0_cell) m.c0_cell = clear;
      const Estimate c = m.c0->threshold();
      if (c.sd > m.opts.target_contrast_sd) targets_met = false;
      Stimulus s;
      s.task = Task::kContrast;
      s.cell = *m.c0_cell;
      s.contrast = m.c0->contrast();
      offer(std::max(1, clear_cells) * kQuestShrink * std::pow(c.sd / m.opts.target_contrast_sd, 2),
            Candidate::kContrastC0, s);
    }
  }

  // The miss rule stalls where the answers cannot settle a region near the
  // criterion: measured, a central haze of 0.14 +- 0.05 whose level rested
  // on the person's Stiles-Crawford rho (drawn 2.6 prior SDs out) held
  // P(missed) at 0.15-0.3 for 2,000 answers, and on the tuning study
  // tune-small-opacities-bright 12 of 30 sessions end by this rule. When
  // P(missed) has not fallen by a fifth in kMissStallAnswers answers and
  // nothing else is left to do, the session ends and says so (fill(): a
  // warning with the probability; the outcome is still read from P).
  const bool stalled = miss_blocks && m.exceedance_at >= 0 && m.field_trials - m.best_p_missed_at >= kMissStallAnswers;
  if (stalled && (targets_met || best.score < kMinScorePerSDecided)) {
    stop_reason_ = "unfound-opacity risk no longer falls";
    return std::nullopt;
  }
  if (targets_met && p_cat >= 0.95 && nothing_unfound()) {
    stop_reason_ = "targets met";
    return std::nullopt;
  }
  // While cataract_present is undecided only a verdict or the budget ends the
  // session (measured: stopping on a low score ended screening sessions
  // "undecided, probably clear" after 30 answers on 10 of 14 cataracts).
  if (p_cat >= 0.95 && best.score < kMinScorePerSDecided && nothing_unfound()) {
    stop_reason_ = "nothing left worth asking";
    return std::nullopt;
  }
  if (best.stimulus.task == Task::kContrast) {
    best.stimulus.n_orientations = m.opts.contrast_orientations;
    Rng rng(m.opts.seed, static_cast<std::uint64_t>(trial_index), RngComponent::kStrategy);
    best.stimulus.orientation = rng.uniform_int(best.stimulus.n_orientations);
  }
  m.last_kind = best.kind;
  if (m.trace) {
    std::fprintf(stderr, "t=%d pmiss=%.3f pi2=%.4f pi1=%.4f logZ1=%.2f logZ0=%.2f pmax=%.3f emis=%.1f eop=%.1f rms=%.3f best=%s k=%d cell=(%d,%d) score=%.4f L=%.3f/%.3f\n",
                 m.field_trials, m.p_missed, pi2, pi1, m.log_evidence_h1(), m.h0->log_evidence(), p_max, e_mis, e_opaque,
                 n_opaque ? std::sqrt(sd2_opaque / n_opaque) : 0.0, task_name(best.stimulus.task),
                 best.stimulus.dot_radius_px, best.stimulus.cell.i, best.stimulus.cell.j, best.score,
                 best.stimulus.luminance_rel, best.stimulus.reference_luminance_rel);
  }
  return best.stimulus;
}

void BayesModel::fill(MapSet& out) const {
  const Impl& m = *impl_;
  // Each cell's H1 belief averaged over the length scales by their evidence,
  // then mixed over the hypotheses.
  const std::vector<double> fw = m.field_weights();
  const auto pr = m.model_probs();
  const auto h0 = m.h0->summary();
  const auto h2 = m.h2->summary();
  const Estimate c0 = m.c0 ? m.c0->threshold() : Estimate{0.05, 0.05};
  int opaque = 0;
  glm::dvec2 sum(0.0);
  for (const Cell& c : cells_within_radius(m.proto, m.pupil.mean)) {
    CellMaps cm;
    cm.cell = c;
    cm.xy_mm = m.xy(c);
    const LinearForm form = m.cell_form(c);
    double p1 = 0.0, e1 = 0.0, e1_2 = 0.0;
    for (std::size_t k = 0; k < m.fields.size(); ++k) {
      const auto [f, v0] = m.fields[k].moments(form);
      const double v = std::max(1e-12, v0);
      const double e = m.link.mean_a(f, v);
      p1 += fw[k] * std_normal_cdf((f - m.f_crit) / std::sqrt(v));
      e1 += fw[k] * e;
      e1_2 += fw[k] * (m.link.var_a(f, v) + e * e);
    }
    cm.p_opaque = std::clamp(pr.h1 * p1 + pr.h2, 0.0, 1.0);  // (rounding can pass 1)
    const auto [mean, var] = m.mixture(pr, e1, std::max(0.0, e1_2 - e1 * e1), h0, h2);
    cm.attenuation = Estimate{mean, std::sqrt(var)};
    const bool is_opaque = cm.p_opaque >= 0.5;
    if (is_opaque) {
      ++opaque;
      sum += cm.xy_mm;
    }
    // PSF and contrast: measured at the probed cells; a cell takes the nearest
    // measured opaque cell's values when it is itself opaque, the clear lens's otherwise.
    const PsfMeasure* psf = nullptr;
    const ContrastMeasure* con = nullptr;
    if (is_opaque) {
      double bd = std::numeric_limits<double>::infinity();
      for (const auto& [pc, meas] : m.psf) {
        const double d = glm::length(m.xy(pc) - cm.xy_mm);
        if (m.psf_trials.count(pc) && d < bd && d <= 1.5 * m.pitch * m.stride) bd = d, psf = meas.get();
      }
      bd = std::numeric_limits<double>::infinity();
      for (const auto& [pc, meas] : m.contrast) {
        const double d = glm::length(m.xy(pc) - cm.xy_mm);
        if (d < bd && d <= 1.5 * m.pitch * m.stride) bd = d, con = meas.get();
      }
    }
    Estimate beta{0.0, 0.05}, sigma{0.0, 0.5};
    if (is_opaque) {
      beta = psf ? psf->beta() : Estimate{std::clamp(mean, 0.0, 1.0), 0.3};
      sigma = psf ? psf->sigma_deg() : Estimate{1.0, 1.0};
      if (con) beta = {std::clamp(1.0 - c0.mean / con->threshold().mean, 0.0, 1.0), 0.1};
    }
    Estimate contrast = c0;
    if (is_opaque) {
      if (con) {
        contrast = con->threshold();
      } else {
        const double ct = beta.mean < 1.0 ? std::min(1.0, c0.mean / (1.0 - beta.mean)) : 1.0;
        contrast = {ct, std::max(c0.sd, ct * 0.3)};
      }
    }
    if (m.wants(MapKind::kPsf)) {
      cm.psf_beta = beta;
      cm.psf_sigma_deg = sigma;
    }
    if (m.wants(MapKind::kContrast)) cm.contrast_threshold = contrast;
    out.cells.push_back(cm);
  }
  out.summary.opacity_area_mm2 = opaque * m.pitch * m.pitch;
  if (opaque > 0) out.summary.opacity_centroid_mm = sum / static_cast<double>(opaque);
  out.summary.cataract_p = p_cataract();
  out.summary.cataract_decision = out.summary.cataract_p >= 0.5;
  if (!out.cells.empty() && opaque * 2 > static_cast<int>(out.cells.size())) {
    out.summary.warnings.push_back(
        "no clear reference region: " + std::to_string(100 * opaque / out.cells.size()) +
        "% of the lens is opaque, so brightness matches fix attenuation only relative to the clearest cells; its "
        "absolute level rests on the scan answers (see the SDs)");
  }
  if (m.exceedance_at >= 0 && m.p_missed > kMaxMissProbability) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.2f", m.p_missed);
    out.summary.warnings.push_back(std::string("P(an opacity lies where the maps say clear) = ") + buf +
                                   " at the last check: the answers could not rule it out (a region near the "
                                   "criterion, or one whose level rests on the person's own parameters); retest or refer");
  }
  const int wide = static_cast<int>(m.halo_wide.size());
  if (wide > 0) {
    out.summary.warnings.push_back("halo wider than the fovea at " + std::to_string(wide) +
                                   " cells: the PSF width there is not measurable, contrast was measured instead");
  }
}

}  // namespace catra
