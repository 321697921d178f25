#include "observers/lens_field.h"

#include <array>
#include <cmath>

#include <boost/math/quadrature/gauss.hpp>

namespace catra {

LensPoint lens_at(const Eye& eye, glm::dvec2 xy) {
  // t = prod t_k, s = prod (t_k + s_k) - t, sigma^2 = sum w_k sigma_k^2 / sum w_k,
  // w_k = s_k / (t_k + s_k) (eye-model.md 3).
  double t = 1.0, ts = 1.0, wsum = 0.0, wsig2 = 0.0;
  for (const Region& r : eye.regions) {
    const double m = r.strength(xy);
    if (m == 0.0) continue;
    const double tk = 1.0 - m * (1.0 - r.transmission);
    const double sk = m * r.scatter;
    t *= tk;
    ts *= tk + sk;
    if (sk > 0.0) {
      const double w = sk / (tk + sk);
      wsum += w;
      wsig2 += w * r.scatter_sigma_deg * r.scatter_sigma_deg;
    }
  }
  LensPoint p;
  p.t = t;
  p.s = ts - t;
  p.sigma_deg = wsum > 0.0 ? std::sqrt(wsig2 / wsum) : 0.0;
  return p;
}

namespace {
constexpr int kRadialNodes = 40;
constexpr int kAngularNodes = 128;

struct DiskRule {
  std::array<double, kRadialNodes> u{};  // r^2 / R^2 in (0, 1)
  std::array<double, kRadialNodes> w{};  // weights summing to 1
  DiskRule() {
    using G = boost::math::quadrature::gauss<double, kRadialNodes>;
    // Boost gives the non-negative abscissae of [-1, 1]; map to [0, 1].
    int k = 0;
    const auto& x = G::abscissa();
    const auto& wt = G::weights();
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (x[i] == 0.0) {
        u[k] = 0.5; w[k++] = 0.5 * wt[i];
        continue;
      }
      u[k] = 0.5 * (1.0 - x[i]); w[k++] = 0.5 * wt[i];
      u[k] = 0.5 * (1.0 + x[i]); w[k++] = 0.5 * wt[i];
    }
  }
};
}  // namespace

Footprint footprint_means(const Eye& eye, glm::dvec2 c, double radius_mm) {
  static const DiskRule rule;
  double sum_t = 0.0, sum_s = 0.0, sum_ss2 = 0.0;
  // Where no region changes across the disk the mean is the value at its
  // centre: exact, and most cells of a mostly clear lens are like that.
  bool constant = true;
  for (const Region& r : eye.regions) constant = constant && r.constant_strength_over_disk(c, radius_mm).has_value();
  if (constant) {
    const LensPoint p = lens_at(eye, c);
    return Footprint{p.t, p.s, p.sigma_deg, p.s * p.sigma_deg * p.sigma_deg};
  }
  for (int k = 0; k < kRadialNodes; ++k) {
    const double r = radius_mm * std::sqrt(rule.u[k]);
    double ring_t = 0.0, ring_s = 0.0, ring_ss2 = 0.0;
    for (int a = 0; a < kAngularNodes; ++a) {
      // Half-step offset and a per-ring twist keep nodes off the axes.
      const double theta = 2.0 * M_PI * (a + 0.5 + 0.37 * k) / kAngularNodes;
      const LensPoint p = lens_at(eye, c + r * glm::dvec2(std::cos(theta), std::sin(theta)));
      ring_t += p.t;
      ring_s += p.s;
      ring_ss2 += p.s * p.sigma_deg * p.sigma_deg;
    }
    sum_t += rule.w[k] * ring_t / kAngularNodes;
    sum_s += rule.w[k] * ring_s / kAngularNodes;
    sum_ss2 += rule.w[k] * ring_ss2 / kAngularNodes;
  }
  Footprint f;
  f.T = sum_t;
  f.S = sum_s;
  f.s_sigma2 = sum_ss2;
  f.Sigma_deg = sum_s > 0.0 ? std::sqrt(sum_ss2 / sum_s) : 0.0;
  return f;
}

double kappa(double sigma_deg) {
  if (sigma_deg <= 0.0) return 0.0;
  return -std::expm1(-kFovealSpotRadiusDeg * kFovealSpotRadiusDeg / (2.0 * sigma_deg * sigma_deg));
}

double foveal_share(const Footprint& f) { return f.T + f.S * kappa(f.Sigma_deg); }
double attenuation(const Footprint& f) { return 1.0 - foveal_share(f); }
double psf_beta(const Footprint& f) {
  const double ts = f.T + f.S;
  return ts > 0.0 ? f.S / ts : std::nan("");
}

}  // namespace catra
