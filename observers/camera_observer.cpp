#include "observers/camera_observer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>

#include <glm/geometric.hpp>

#include "engine/core/rng.h"
#include "engine/optics/geometry.h"
#include "observers/lens_field.h"

namespace catra {
namespace {

// Pixel-integrated 1D Gaussian: the share of N(mu, sigma) in pixel k of
// [-r, r] (k - 1/2 .. k + 1/2). Light beyond the picture is lost, as it is
// beyond a real sensor's crop.
std::vector<double> taps(double mu, double sigma, int r) {
  std::vector<double> t(static_cast<std::size_t>(2 * r + 1));
  const double s = sigma * std::numbers::sqrt2;
  for (int k = -r; k <= r; ++k) {
    t[static_cast<std::size_t>(k + r)] = 0.5 * (std::erf((k + 0.5 - mu) / s) - std::erf((k - 0.5 - mu) / s));
  }
  return t;
}

// Poisson(mean) by inversion of the uniform u; for means below 30 (expose()
// takes the normal approximation from there on).
double poisson(double mean, double u) {
  if (mean <= 0.0) return 0.0;
  double p = std::exp(-mean), cdf = p;
  int k = 0;
  while (u > cdf && k < 200) {
    ++k;
    p *= mean / k;
    cdf += p;
  }
  return k;
}

}  // namespace

double CameraParams::deg_per_px() const {
  return std::atan(pixel_pitch_um * 1e-3 / focal_length_mm) * 180.0 / std::numbers::pi;
}

double SensorPicture::disk_sum(double radius_px, double clipped_e) const {
  double sum = 0.0;
  for (int y = -radius; y <= radius; ++y) {
    for (int x = -radius; x <= radius; ++x) {
      if (x * x + y * y > radius_px * radius_px) continue;
      const double v = at(x, y);
      sum += std::isinf(v) ? clipped_e : v;
    }
  }
  return sum;
}

CameraObserver::CameraObserver(Eye eye, Prototype prototype, std::uint64_t seed, CameraParams params)
    : eye_(std::move(eye)), prototype_(std::move(prototype)), seed_(seed), p_(params) {}

CameraObserver::Light CameraObserver::trace(glm::dvec2 nominal_mm, double radius_mm, bool clear) const {
  const glm::dvec2 centre = real_from_nominal_mm(nominal_mm, eye_.cornea_to_lens_mm, eye_.axial_length_mm);
  const int n = std::max(p_.samples_across, 2);
  const double h = 2.0 * radius_mm / n;
  Light light;
  // Scatter lobes by width, in bins of 2% (a person tells widths apart at
  // 15%): each bin keeps its light and its mean sigma^2, so the picture's
  // second moment is exact, and a footprint over a soft edge gives a few
  // lobes, not one per sample.
  std::map<long, std::pair<double, double>> lobes;  // bin -> (sum s, sum s sigma^2)
  auto add_lobe = [&](double s, double sigma) {
    auto& [w, ws2] = lobes[std::lround(std::log(sigma) / std::log(1.02))];
    w += s;
    ws2 += s * sigma * sigma;
  };
  int samples = 0;
  for (int b = 0; b < n; ++b) {
    for (int a = 0; a < n; ++a) {
      const glm::dvec2 d = h * glm::dvec2(a + 0.5 - 0.5 * n, b + 0.5 - 0.5 * n);
      if (glm::length(d) > radius_mm) continue;
      ++samples;
      if (clear) {
        light.direct += 1.0;
        continue;
      }
      const glm::dvec2 q = centre + d;
      if (glm::length(q) > eye_.pupil_radius_mm) continue;  // the iris: the camera's aperture
      const LensPoint f = lens_at(eye_, q);
      light.direct += f.t;
      if (f.s > 0.0) {
        if (f.sigma_deg > 0.0) {
          add_lobe(f.s, f.sigma_deg);
        } else {
          light.direct += f.s;
        }
      }
    }
  }
  if (samples == 0) {
    // A footprint narrower than the sampling: one sample at its centre.
    samples = 1;
    const LensPoint f = lens_at(eye_, centre);
    const bool inside = clear || glm::length(centre) <= eye_.pupil_radius_mm;
    light.direct = inside ? (clear ? 1.0 : f.t) : 0.0;
    if (inside && !clear && f.s > 0.0) {
      if (f.sigma_deg > 0.0) add_lobe(f.s, f.sigma_deg);
      else light.direct += f.s;
    }
  }
  light.direct /= samples;
  for (const auto& [k, m] : lobes) light.lobes.push_back({m.first / samples, std::sqrt(m.second / m.first)});
  return light;
}

std::vector<double> CameraObserver::expected(const Light& light, double l, double exposure, int r) const {
  const int side = 2 * r + 1;
  std::vector<double> e(static_cast<std::size_t>(side) * side, 0.0);
  const double deg_px = p_.deg_per_px();
  auto add = [&](double weight, double sigma_px) {
    const auto t = taps(0.0, sigma_px, r);
    const double scale = l * exposure * p_.beam_electrons * weight;
    for (int y = 0; y < side; ++y) {
      for (int x = 0; x < side; ++x) e[static_cast<std::size_t>(y) * side + x] += scale * t[y] * t[x];
    }
  };
  if (light.direct > 0.0) add(light.direct, p_.lens_blur_px);
  for (const auto& [w, sigma_deg] : light.lobes) {
    const double s = sigma_deg / deg_px;
    add(w, std::sqrt(s * s + p_.lens_blur_px * p_.lens_blur_px));
  }
  return e;
}

SensorPicture CameraObserver::expose(const std::vector<double>& mean_e, int r, Rng& rng) const {
  SensorPicture pic;
  pic.radius = r;
  pic.e.resize(mean_e.size());
  const double max_dn = std::ldexp(1.0, p_.bits) - 1.0;
  const double gain = p_.full_well_e / (max_dn - p_.black_level_dn);  // electrons per DN
  for (std::size_t k = 0; k < mean_e.size(); ++k) {
    // From 30 electrons on, photon and read noise together are one normal
    // of variance mean + read^2 (the Poisson's normal approximation); below,
    // the Poisson by inversion of one uniform, and the read noise apart.
    const double mean = mean_e[k];
    double signal;
    if (mean >= 30.0) {
      signal = std::min(std::max(0.0, mean + std::sqrt(mean + p_.read_noise_e * p_.read_noise_e) * rng.normal()), p_.full_well_e);
    } else {
      signal = poisson(mean, rng.uniform()) + rng.normal() * p_.read_noise_e;
    }
    const double dn = std::clamp(std::round(signal / gain) + p_.black_level_dn, 0.0, max_dn);
    pic.e[k] = (dn - p_.black_level_dn) * gain;
    if (dn >= max_dn) pic.e[k] = std::numeric_limits<double>::infinity();  // clipped: marked for HDR
  }
  return pic;
}

SensorPicture CameraObserver::hdr(const Light& light, double l, int r, Rng& rng) const {
  const SensorPicture shorter = expose(expected(light, l, 1.0, r), r, rng);
  const SensorPicture longer = expose(expected(light, l, p_.hdr_ratio, r), r, rng);
  SensorPicture merged = shorter;
  for (std::size_t k = 0; k < merged.e.size(); ++k) {
    // The long exposure where it was not clipped; the short one where it
    // was (and the short's clipping, were the light brighter still, kept at
    // the full well).
    merged.e[k] = std::isinf(longer.e[k]) ? (std::isinf(shorter.e[k]) ? p_.full_well_e : shorter.e[k])
                                          : longer.e[k] / p_.hdr_ratio;
  }
  return merged;
}

namespace {

// Whether window pixel (x, y) (visual-field coordinates, y up) is in the
// Landolt C of stroke `stroke_px` opening towards orientation k of n: the
// ring between 1.5 and 2.5 strokes from the centre, less the gap of one
// stroke's width on the opening's side.
bool in_landolt_c(int x, int y, int orientation, int n, double stroke_px) {
  const double rr = std::hypot(x, y);
  if (rr < 1.5 * stroke_px || rr > 2.5 * stroke_px) return false;
  const double a = 2.0 * std::numbers::pi * orientation / n;
  const double along = x * std::cos(a) + y * std::sin(a);
  const double across = -x * std::sin(a) + y * std::cos(a);
  return !(along > 0.0 && std::abs(across) < stroke_px / 2.0);
}

}  // namespace

const CameraObserver::LandoltTemplates& CameraObserver::landolt_templates(int n) {
  if (landolt_.n == n) return landolt_;
  const double deg_px = p_.deg_per_px();
  const double stroke_px = p_.letter_stroke_deg / deg_px;
  const int rw = static_cast<int>(std::ceil(p_.window_radius_deg / deg_px));
  const int side = 2 * rw + 1;
  landolt_ = LandoltTemplates{};
  landolt_.n = n;
  for (int k = 0; k < n; ++k) {
    std::vector<unsigned char> inside(static_cast<std::size_t>(side) * side, 0);
    double mean = 0.0;
    int count = 0;
    for (int y = -rw; y <= rw; ++y) {
      for (int x = -rw; x <= rw; ++x) {
        if (x * x + y * y > rw * rw) continue;
        const bool in = in_landolt_c(x, y, k, n, stroke_px);
        inside[static_cast<std::size_t>((y + rw) * side + x + rw)] = in ? 1 : 0;
        mean += in ? 1.0 : 0.0;
        ++count;
      }
    }
    landolt_.inside.push_back(std::move(inside));
    landolt_.mean.push_back(mean / count);
  }
  return landolt_;
}

Response CameraObserver::respond(const Presented& pr, int trial_index) {
  const auto index = static_cast<std::uint64_t>(trial_index);
  Rng noise(seed_, index, RngComponent::kCameraNoise);
  Rng timing(seed_, index, RngComponent::kObserverTiming);
  const Stimulus& s = pr.stimulus;
  const double deg_px = p_.deg_per_px();
  const double disk_px = p_.foveal_radius_deg / deg_px;
  const int small_r = static_cast<int>(std::ceil(disk_px)) + 3;
  Response r;
  switch (s.task) {
    case Task::kPupil: {
      // The ring's beams all come to the fovea through the pinhole; each is
      // traced where it crosses the lens.
      const double nominal_r = s.ring_radius_mm;
      Light ring, calibration;
      for (int k = 0; k < p_.ring_beams; ++k) {
        const double a = 2.0 * std::numbers::pi * k / p_.ring_beams;
        const glm::dvec2 at = nominal_r * glm::dvec2(std::cos(a), std::sin(a));
        const Light one = trace(at, pr.beam_radius_mm, false);
        ring.direct += one.direct / p_.ring_beams;
        for (auto [w, sg] : one.lobes) ring.lobes.push_back({w / p_.ring_beams, sg});
        calibration.direct += trace(at, pr.beam_radius_mm, true).direct / p_.ring_beams;
      }
      const SensorPicture pic = expose(expected(ring, s.luminance_rel, 1.0, small_r), small_r, noise);
      const auto ref = expected(calibration, s.luminance_rel, 1.0, small_r);
      SensorPicture ref_pic{small_r, ref};
      r.yes = pic.disk_sum(disk_px, p_.full_well_e) >= p_.ring_seen_share * ref_pic.disk_sum(disk_px);
      break;
    }
    case Task::kScan: {
      const Light light = trace(pr.lens_xy_mm, pr.beam_radius_mm, false);
      const SensorPicture pic = expose(expected(light, s.luminance_rel, 1.0, small_r), small_r, noise);
      SensorPicture ref{small_r, expected(trace(pr.lens_xy_mm, pr.beam_radius_mm, true), s.luminance_rel, 1.0, small_r)};
      r.yes = pic.disk_sum(disk_px, p_.full_well_e) < (1.0 - p_.fading_threshold) * ref.disk_sum(disk_px);
      break;
    }
    case Task::kBrightness: {
      const SensorPicture test = expose(expected(trace(pr.lens_xy_mm, pr.beam_radius_mm, false), s.luminance_rel, 1.0, small_r),
                                        small_r, noise);
      const SensorPicture ref = expose(expected(trace(pr.reference_lens_xy_mm, pr.reference_beam_radius_mm, false),
                                                s.reference_luminance_rel, 1.0, small_r),
                                       small_r, noise);
      r.yes = test.disk_sum(disk_px, p_.full_well_e) > ref.disk_sum(disk_px, p_.full_well_e);
      break;
    }
    case Task::kContrast: {
      // The C in its white window, through the cell: t of the light sharp
      // (the camera lens's blur), each lobe's share blurred by its sigma.
      const Light light = trace(pr.lens_xy_mm, pr.beam_radius_mm, false);
      const double stroke_px = p_.letter_stroke_deg / deg_px;
      const int rw = static_cast<int>(std::ceil(p_.window_radius_deg / deg_px));
      const int side = 2 * rw + 1;
      const int n = std::max(1, s.n_orientations);
      auto in_letter = [&](int x, int y, int orientation) { return in_landolt_c(x, y, orientation, n, stroke_px); };
      // The pattern in visual-field coordinates (y up; the camera's picture
      // turned upright): window white, letter darker by the contrast.
      std::vector<double> pattern(static_cast<std::size_t>(side) * side, 0.0);
      for (int y = -rw; y <= rw; ++y) {
        for (int x = -rw; x <= rw; ++x) {
          if (x * x + y * y > rw * rw) continue;
          pattern[static_cast<std::size_t>((y + rw) * side + x + rw)] = in_letter(x, y, s.orientation) ? 1.0 - s.contrast : 1.0;
        }
      }
      // Electrons per pixel of full white: a white field as bright per
      // pixel as the dot's brightest pixel.
      const double field_e = 0.55 * p_.full_well_e;
      std::vector<double> image(pattern.size(), 0.0);
      auto blur_add = [&](double weight, double sigma_px) {
        // Separable Gaussian over the window, evaluated within it.
        // (Taps beyond 6 sigma, 1.5e-8 of the peak, are left out.)
        const auto t = taps(0.0, sigma_px, 2 * rw);
        const int reach = std::min(2 * rw, static_cast<int>(std::ceil(6.0 * sigma_px)) + 1);
        std::vector<double> tmp(pattern.size(), 0.0);
        for (int y = 0; y < side; ++y) {
          for (int x = 0; x < side; ++x) {
            double acc = 0.0;
            for (int u = std::max(0, x - reach); u <= std::min(side - 1, x + reach); ++u) {
              acc += pattern[static_cast<std::size_t>(y * side + u)] * t[static_cast<std::size_t>(x - u + 2 * rw)];
            }
            tmp[static_cast<std::size_t>(y * side + x)] = acc;
          }
        }
        for (int y = 0; y < side; ++y) {
          for (int x = 0; x < side; ++x) {
            double acc = 0.0;
            for (int v = std::max(0, y - reach); v <= std::min(side - 1, y + reach); ++v) {
              acc += tmp[static_cast<std::size_t>(v * side + x)] * t[static_cast<std::size_t>(y - v + 2 * rw)];
            }
            image[static_cast<std::size_t>(y * side + x)] += weight * field_e * s.luminance_rel * acc;
          }
        }
      };
      blur_add(light.direct, p_.lens_blur_px);
      for (const auto& [w, sg] : light.lobes) blur_add(w, std::hypot(sg / deg_px, p_.lens_blur_px));
      const SensorPicture pic = expose(image, rw, noise);
      // Correlation with each orientation's zero-mean template: the letter
      // is dark, so the right one correlates least with the light.
      const LandoltTemplates& templates = landolt_templates(n);
      int best = 0;
      double best_score = INFINITY;
      for (int k = 0; k < n; ++k) {
        const std::vector<unsigned char>& inside = templates.inside[static_cast<std::size_t>(k)];
        const double mean = templates.mean[static_cast<std::size_t>(k)];
        double score = 0.0;
        for (int y = -rw; y <= rw; ++y) {
          for (int x = -rw; x <= rw; ++x) {
            if (x * x + y * y > rw * rw) continue;
            const double v = std::isinf(pic.at(x, y)) ? p_.full_well_e : pic.at(x, y);
            score += v * ((inside[static_cast<std::size_t>((y + rw) * side + x + rw)] ? 1.0 : 0.0) - mean);
          }
        }
        if (score < best_score) {
          best_score = score;
          best = k;
        }
      }
      r.orientation = best;
      r.yes = best == s.orientation;
      break;
    }
    case Task::kPsf: {
      const int rf = static_cast<int>(std::ceil(p_.fovea_radius_deg / deg_px));
      const Light test_light = trace(pr.lens_xy_mm, pr.beam_radius_mm, false);
      Light model;  // through a clear lens: (1 - beta') point + beta' g(sigma')
      model.direct = 1.0 - std::clamp(s.model_beta, 0.0, 1.0);
      if (s.model_beta > 0.0) model.lobes.push_back({std::clamp(s.model_beta, 0.0, 1.0), std::max(s.model_sigma_deg, 1e-3)});
      // The model pattern is shown as bright as the test in its centre
      // (display/layout: the centre at full white); the measures below are
      // ratios, so the level only sets the noise.
      const SensorPicture test = hdr(test_light, s.luminance_rel, rf, noise);
      const SensorPicture pattern = hdr(model, s.luminance_rel, rf, noise);
      auto halo = [&](const SensorPicture& pic) {
        double all = 0.0, out = 0.0, r2 = 0.0;
        for (int y = -rf; y <= rf; ++y) {
          for (int x = -rf; x <= rf; ++x) {
            const double d2 = x * x + y * y;
            if (d2 > rf * rf) continue;
            const double v = std::max(0.0, pic.at(x, y));
            all += v;
            if (d2 > p_.core_radius_px * p_.core_radius_px) {
              out += v;
              r2 += v * d2;
            }
          }
        }
        return std::pair{all > 0.0 ? out / all : 0.0, out > 0.0 ? std::sqrt(r2 / out) : 0.0};
      };
      const auto [share_test, width_test] = halo(test);
      const auto [share_model, width_model] = halo(pattern);
      r.yes = share_model > share_test;
      r.yes2 = width_model > width_test;
      break;
    }
  }
  // An automatic scan position passed without a press costs the dwell time;
  // every other answer costs a log-normal response time (the eye file's).
  const double rt = timing.lognormal_mean_cv(eye_.observer.response_time_s, eye_.observer.response_time_cv);
  r.response_time_s = (s.task == Task::kScan && !r.yes) ? s.dwell_s : rt;
  time_s_ += r.response_time_s;
  return r;
}

Status CameraObserver::replay(const Trial& logged) {
  const Response r = respond(logged.presented, logged.index);
  const Response& l = logged.response;
  if (r.yes != l.yes || r.yes2 != l.yes2 || r.orientation != l.orientation || r.response_time_s != l.response_time_s) {
    return Error{"session log: trial " + std::to_string(logged.index) +
                 " was answered differently by this camera observer (another eye, seed or catra version?)"};
  }
  return {};
}

}  // namespace catra
