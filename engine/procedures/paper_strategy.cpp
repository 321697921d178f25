#include "engine/procedures/paper_strategy.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

#include "engine/core/rng.h"
#include "engine/optics/geometry.h"
#include "engine/procedures/map_assembly.h"

namespace catra {

namespace {

int floor_mod(int a, int k) { return ((a % k) + k) % k; }

}  // namespace

PaperStrategy::PaperStrategy(Prototype prototype, SessionOptions options, std::unique_ptr<MeasurementMethod> method,
                             std::string name)
    : prototype_(std::move(prototype)),
      options_(std::move(options)),
      pitch_mm_(scan_pitch_mm(prototype_)),
      beam_radius_mm_(beam_radius_mm(prototype_, 0)),
      method_(std::move(method)),
      name_(std::move(name)),
      pupil_(method_->pupil()) {}

double PaperStrategy::radius_of(Cell c) const { return glm::length(lens_from_pixel_mm(prototype_, c)); }

double PaperStrategy::known_transmission(Cell c) const {
  const double r = radius_of(c);
  const double phi = pupil_share(beam_radius_mm_, pupil_->radius_mm().mean, r);
  return phi * std::pow(10.0, -map_assembly::kStilesCrawfordRho * r * r);
}

Estimate PaperStrategy::attenuation_from_match(Cell test, double x, double se) const {
  // At the match B_test = B_ref:  L_t K_t A_t = L_r K_r, so A_t = (L_r / L_t) K_r / K_t
  // with A = T + S kappa the lens's share (eye-model.md 6), K the known factors.
  const double k_test = known_transmission(test);
  const double k_ref = known_transmission(*reference_);
  const double a_share = k_test > 0.0 ? std::exp(x) * k_ref / k_test : 0.0;
  return {std::clamp(1.0 - a_share, 0.0, 1.0), std::max(0.01, a_share * se)};
}

void PaperStrategy::start_scan() {
  const double r_est = pupil_->radius_mm().mean;
  // Only cells whose footprint lies inside the measured pupil: elsewhere the
  // iris fades the dot, whatever the lens.
  std::vector<Cell> inner;
  for (const Cell& c : cells_within_radius(prototype_, r_est)) {
    if (radius_of(c) + beam_radius_mm_ <= r_est) inner.push_back(c);
  }
  if (inner.empty()) inner.push_back(Cell{0, 0});
  stride_ = 1;
  if (options_.scan_points > 0) {
    // The sub-lattice spacing whose cell count comes closest to N.
    std::size_t best_diff = std::numeric_limits<std::size_t>::max();
    for (int k = 1; k <= 64; ++k) {
      std::size_t count = 0;
      for (const Cell& c : inner) count += (floor_mod(c.i, k) == 0 && floor_mod(c.j, k) == 0);
      if (count == 0) break;
      const std::size_t diff = count > static_cast<std::size_t>(options_.scan_points)
                                   ? count - options_.scan_points
                                   : options_.scan_points - count;
      if (diff < best_diff) {
        best_diff = diff;
        stride_ = k;
      }
    }
  }
  scan_cells_.clear();
  for (const Cell& c : inner) {
    if (floor_mod(c.i, stride_) == 0 && floor_mod(c.j, stride_) == 0) scan_cells_.push_back(c);
  }
  scan_pos_ = 0;
  phase_ = Phase::kScan;
}

void PaperStrategy::after_scan() {
  if (faded_.empty()) {
    phase_ = Phase::kBrightness;  // nothing to match; advance() moves on
    work_pos_ = 0;
    advance();
    return;
  }
  // Slow down over the faded positions and their neighbours on the scan lattice.
  const std::set<Cell> lattice(scan_cells_.begin(), scan_cells_.end());
  std::set<Cell> wanted;
  for (const Cell& f : faded_) {
    for (int dj = -1; dj <= 1; ++dj) {
      for (int di = -1; di <= 1; ++di) {
        const Cell n{f.i + di * stride_, f.j + dj * stride_};
        if (lattice.count(n)) wanted.insert(n);
      }
    }
  }
  slow_cells_.clear();
  for (const Cell& c : scan_cells_) {
    if (wanted.count(c)) slow_cells_.push_back(c);
  }
  scan_pos_ = 0;
  phase_ = Phase::kSlowScan;
}

void PaperStrategy::after_slow_scan() {
  for (const Cell& c : scan_cells_) {
    if (marked_.count(c)) marked_order_.push_back(c);
  }
  if (options_.screen) {
    // Screening: the slowed scan decides cataract_present; nothing to match.
    phase_ = Phase::kDone;
    return;
  }
  // Reference: the clear scanned cell farthest from every mark, among those
  // whose beam stays inside the pupil even if the measured radius is two SDs
  // too large (a reference the iris dims makes every match too bright).
  const Estimate pupil = pupil_->radius_mm();
  const double safe_radius_mm = pupil.mean - 2.0 * pupil.sd - beam_radius_mm_;
  bool any_safe = false;
  for (const Cell& c : scan_cells_) any_safe |= !marked_.count(c) && radius_of(c) <= safe_radius_mm;
  double best = -1.0;
  for (const Cell& c : scan_cells_) {
    if (marked_.count(c)) continue;
    if (any_safe && radius_of(c) > safe_radius_mm) continue;
    double nearest = std::numeric_limits<double>::infinity();
    for (const Cell& m : marked_order_) {
      nearest = std::min(nearest, glm::length(lens_from_pixel_mm(prototype_, c) - lens_from_pixel_mm(prototype_, m)));
    }
    if (nearest > best) {
      best = nearest;
      reference_ = c;
    }
  }
  if (!reference_ && !marked_order_.empty()) {
    // Every cell is marked: no clear reference. Match against the centre, so
    // attenuation is relative to it (the paper's warning about uniform cataracts).
    reference_ = scan_cells_.front();
    for (const Cell& c : scan_cells_) {
      if (radius_of(c) < radius_of(*reference_)) reference_ = c;
    }
    reference_is_clear_ = false;
  }
  if (wants(MapKind::kContrast) && !wants(MapKind::kPsf)) wide_cells_ = marked_order_;
  phase_ = Phase::kBrightness;
  work_pos_ = 0;
  advance();
}

void PaperStrategy::start_brightness(std::size_t k) {
  const double lo = std::log(1.0 / prototype_.contrast_ratio);
  work_pos_ = k;
  brightness_ = method_->brightness(lo, -lo);
}

void PaperStrategy::start_psf(std::size_t k) {
  const Cell cell = marked_order_[k];
  const double a = results_[cell].attenuation ? results_[cell].attenuation->mean : 0.3;
  work_pos_ = k;
  psf_ = method_->psf(std::clamp(a, 0.05, 0.95));  // the paper: beta starts from the measured attenuation
}

void PaperStrategy::advance() {
  // Falls through the phases until one has work left.
  for (;;) {
    switch (phase_) {
      case Phase::kBrightness:
        if (reference_ && work_pos_ < marked_order_.size()) {
          start_brightness(work_pos_);
          return;
        }
        phase_ = Phase::kPsf;
        work_pos_ = 0;
        continue;
      case Phase::kPsf:
        if (wants(MapKind::kPsf) && reference_ && work_pos_ < marked_order_.size()) {
          start_psf(work_pos_);
          return;
        }
        phase_ = Phase::kContrastReference;
        continue;
      case Phase::kContrastReference:
        if ((wants(MapKind::kContrast) || (wants(MapKind::kPsf) && !wide_cells_.empty())) && !contrast_reference_) {
          contrast_ = method_->contrast(options_.contrast_orientations);
          return;
        }
        phase_ = Phase::kContrastCells;
        work_pos_ = 0;
        continue;
      case Phase::kContrastCells:
        if (work_pos_ < wide_cells_.size()) {
          contrast_ = method_->contrast(options_.contrast_orientations);
          return;
        }
        phase_ = Phase::kDone;
        return;
      default:
        return;
    }
  }
}

std::optional<Stimulus> PaperStrategy::next() {
  Stimulus s;
  switch (phase_) {
    case Phase::kPupil:
      s.task = Task::kPupil;
      s.ring_radius_mm = pupil_->ring_radius_mm();
      return s;
    case Phase::kScan:
    case Phase::kSlowScan:
      s.task = Task::kScan;
      s.cell = phase_ == Phase::kScan ? scan_cells_[scan_pos_] : slow_cells_[scan_pos_];
      s.luminance_rel = 1.0;
      s.dwell_s = phase_ == Phase::kScan ? options_.scan_dwell_s : options_.slow_scan_dwell_s;
      return s;
    case Phase::kBrightness: {
      s.task = Task::kBrightness;
      s.cell = marked_order_[work_pos_];
      s.reference_cell = *reference_;
      const double x = brightness_->log_ratio();  // ln(L_ref / L_test)
      s.reference_luminance_rel = x <= 0.0 ? std::exp(x) : 1.0;
      s.luminance_rel = x <= 0.0 ? 1.0 : std::exp(-x);
      return s;
    }
    case Phase::kPsf:
      s.task = Task::kPsf;
      s.cell = marked_order_[work_pos_];
      s.reference_cell = *reference_;
      s.model_beta = psf_->model_beta();
      s.model_sigma_deg = psf_->model_sigma_deg();
      return s;
    case Phase::kContrastReference:
    case Phase::kContrastCells: {
      s.task = Task::kContrast;
      s.cell = phase_ == Phase::kContrastReference ? (reference_ ? *reference_ : Cell{0, 0}) : wide_cells_[work_pos_];
      s.contrast_target = phase_ == Phase::kContrastReference ? ContrastTarget::kClearLens : ContrastTarget::kCell;
      s.contrast = contrast_->contrast();
      s.n_orientations = options_.contrast_orientations;
      Rng rng(options_.seed, static_cast<std::uint64_t>(trials_told_), RngComponent::kStrategy);
      s.orientation = rng.uniform_int(s.n_orientations);
      return s;
    }
    case Phase::kDone:
      return std::nullopt;
  }
  return std::nullopt;
}

void PaperStrategy::tell(const Trial& trial) {
  ++trials_told_;
  const Stimulus& shown = trial.presented.stimulus;
  const Response& r = trial.response;
  switch (phase_) {
    case Phase::kPupil:
      pupil_->tell(shown.ring_radius_mm, r.yes);
      if (pupil_->done()) start_scan();
      break;
    case Phase::kScan:
      if (r.yes) faded_.insert(shown.cell);
      if (++scan_pos_ == scan_cells_.size()) after_scan();
      break;
    case Phase::kSlowScan:
      if (r.yes) marked_.insert(shown.cell);
      if (++scan_pos_ == slow_cells_.size()) after_slow_scan();
      break;
    case Phase::kBrightness: {
      const double x = std::log(shown.reference_luminance_rel / shown.luminance_rel);
      brightness_->tell(x, /*test_brighter=*/r.yes);
      if (brightness_->done()) {
        const Cell cell = marked_order_[work_pos_];
        const Estimate match = brightness_->match_log_ratio();
        results_[cell].attenuation = attenuation_from_match(cell, match.mean, match.sd);
        brightness_.reset();
        ++work_pos_;
        advance();
      }
      break;
    }
    case Phase::kPsf:
      psf_->tell(shown.model_beta, shown.model_sigma_deg, /*model_stronger=*/r.yes, /*model_wider=*/r.yes2);
      if (psf_->done()) {
        const Cell cell = marked_order_[work_pos_];
        CellResult& res = results_[cell];
        res.beta = psf_->beta();
        res.sigma_deg = psf_->sigma_deg();
        const double sigma = res.sigma_deg->mean;
        // The adjustment cannot settle on a halo wider than the fovea: it
        // wanders at or beyond the fovea radius.
        if (map_assembly::halo_wider_than_fovea(sigma)) {
          res.halo_wider_than_fovea = true;
          wide_cells_.push_back(cell);
        }
        psf_.reset();
        ++work_pos_;
        advance();
      }
      break;
    case Phase::kContrastReference:
    case Phase::kContrastCells:
      contrast_->tell(shown.contrast, r.orientation == shown.orientation);
      if (contrast_->done()) {
        if (phase_ == Phase::kContrastReference) {
          contrast_reference_ = contrast_->threshold();
        } else {
          results_[wide_cells_[work_pos_]].contrast = contrast_->threshold();
          ++work_pos_;
        }
        contrast_.reset();
        advance();
      }
      break;
    case Phase::kDone:
      break;
  }
}

MapSet PaperStrategy::maps() const {
  MapSet m;
  m.prototype = prototype_.name;
  m.strategy = name_;
  m.opacity_criterion = options_.opacity_criterion;
  m.pupil_radius_mm = pupil_->radius_mm();
  m.pitch_mm = pitch_mm_;
  m.beam_radius_mm = beam_radius_mm_;

  const double crit = options_.opacity_criterion;
  const Estimate c0 = contrast_reference_.value_or(map_assembly::kUnmeasuredContrastReference);

  // Values at every scanned node (a node whose scan is not done is left out).
  struct Node {
    double opaque = 0.0;
    Estimate a, beta, sigma, contrast;
  };
  std::map<Cell, Node> nodes;
  const bool scan_done = phase_ != Phase::kPupil && phase_ != Phase::kScan && phase_ != Phase::kSlowScan;
  const std::size_t scanned = phase_ == Phase::kScan ? scan_pos_ : (phase_ == Phase::kPupil ? 0 : scan_cells_.size());
  for (std::size_t k = 0; k < scanned; ++k) {
    const Cell c = scan_cells_[k];
    Node n;
    const bool marked = scan_done ? marked_.count(c) > 0 : faded_.count(c) > 0;
    if (!marked) {
      n.a = {0.0, kUnmarkedAttenuationSd};
      n.beta = map_assembly::kClearBeta;
      n.sigma = map_assembly::kClearSigmaDeg;
      n.contrast = c0;
    } else {
      auto it = results_.find(c);
      const CellResult* res = it == results_.end() ? nullptr : &it->second;
      // A mark without a match (screening, or a session cut short) says the
      // dot faded: attenuation about the fading threshold, loosely known.
      n.a = (res && res->attenuation) ? *res->attenuation : Estimate{0.3, 0.2};
      n.opaque = (res && res->attenuation) ? (n.a.mean >= crit ? 1.0 : 0.0) : 1.0;
      n.beta = (res && res->beta) ? *res->beta : Estimate{n.a.mean, map_assembly::kBetaFromAttenuationSd};
      n.sigma = (res && res->sigma_deg) ? *res->sigma_deg : map_assembly::kUnmatchedSigmaDeg;
      if (res && res->contrast) {
        n.contrast = *res->contrast;
        n.beta = {map_assembly::beta_from_contrast_threshold(c0.mean, res->contrast->mean),
                  map_assembly::kBetaFromContrastSd};
      } else {
        const double ct = map_assembly::contrast_threshold_through_halo(c0.mean, n.beta.mean);
        n.contrast = {ct, ct * map_assembly::kPredictedContrastRelativeSd};
      }
    }
    nodes.emplace(c, n);
  }

  // Linear interpolation between scanned nodes (bilinear on the sub-lattice,
  // renormalised over the corners that were scanned), else the nearest node.
  auto weights = [&](Cell c) {
    std::vector<std::pair<const Node*, double>> w;
    const auto corners = map_assembly::lattice_weights(c, stride_, [&](Cell n) { return nodes.count(n) > 0; });
    for (const auto& [corner, wt] : corners) w.emplace_back(&nodes.at(corner), wt);
    if (!w.empty()) return w;
    double best = std::numeric_limits<double>::infinity();
    const Node* nearest = nullptr;
    for (const auto& [cell, node] : nodes) {
      const double d = std::hypot(cell.i - c.i, cell.j - c.j);
      if (d < best) {
        best = d;
        nearest = &node;
      }
    }
    if (nearest) w.emplace_back(nearest, 1.0);
    return w;
  };
  auto mix = [](const std::vector<std::pair<const Node*, double>>& w, Estimate Node::*field) {
    Estimate e{0.0, 0.0};
    for (const auto& [n, wt] : w) {
      e.mean += wt * (n->*field).mean;
      e.sd += wt * (n->*field).sd;
    }
    return e;
  };

  for (const Cell& c : cells_within_radius(prototype_, m.pupil_radius_mm.mean)) {
    CellMaps cm;
    cm.cell = c;
    cm.xy_mm = lens_from_pixel_mm(prototype_, c);
    const auto w = weights(c);
    if (w.empty()) {
      cm.p_opaque = 0.0;
      cm.attenuation = Estimate{0.0, 0.5};
    } else {
      for (const auto& [n, wt] : w) cm.p_opaque += wt * n->opaque;
      cm.attenuation = mix(w, &Node::a);
      if (wants(MapKind::kPsf)) {
        cm.psf_beta = mix(w, &Node::beta);
        cm.psf_sigma_deg = mix(w, &Node::sigma);
      }
      if (wants(MapKind::kContrast)) cm.contrast_threshold = mix(w, &Node::contrast);
    }
    m.cells.push_back(cm);
  }

  int opaque = 0;
  glm::dvec2 sum(0.0);
  for (const CellMaps& c : m.cells) {
    if (c.p_opaque >= 0.5) {
      ++opaque;
      sum += c.xy_mm;
    }
  }
  m.summary.opacity_area_mm2 = opaque * pitch_mm_ * pitch_mm_;
  if (opaque > 0) m.summary.opacity_centroid_mm = sum / static_cast<double>(opaque);
  m.summary.cataract_decision = opaque > 0;
  m.summary.cataract_p = opaque > 0 ? 1.0 : 0.0;
  if (!reference_is_clear_) {
    m.summary.warnings.push_back(
        "no clear reference region: every scanned cell faded, so attenuation is relative to the centre cell, "
        "not absolute");
  } else if (scan_done && !scan_cells_.empty() && marked_.size() * 2 > scan_cells_.size()) {
    // Most of the lens faded: the "clear" reference is most likely a cell the
    // person happened to pass, inside the same cataract (the paper's warning
    // about relative matching on a uniform cataract).
    m.summary.warnings.push_back("no clear reference region: " +
                                 std::to_string(100 * marked_.size() / scan_cells_.size()) +
                                 "% of the scanned lens faded, so the reference may itself be opaque and "
                                 "attenuation is relative to it, not absolute");
  }
  int wide = 0;
  for (const auto& [cell, res] : results_) wide += res.halo_wider_than_fovea;
  if (wide > 0) m.summary.warnings.push_back(map_assembly::halo_wider_than_fovea_warning(wide));
  if (phase_ != Phase::kDone) {
    m.summary.warnings.push_back("the session ended before the " + name_ + " method finished: the maps are partial");
  }
  return m;
}

}  // namespace catra
