// Strength and signed distance of each region shape (eye-model.md 2).
#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include "observers/eye.h"

namespace catra {

namespace {

double distance_to_segment(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b) {
  const glm::dvec2 ab = b - a;
  const double len2 = glm::dot(ab, ab);
  const double t = len2 > 0.0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
  return glm::length(p - (a + t * ab));
}

// Distance from (y0, y1), both >= 0, to the ellipse with semi-axes e0 >= e1 > 0,
// by bisection on the Lagrange parameter (D. Eberly, "Distance from a point to
// an ellipse", Geometric Tools, 2013): exact to the last bits, no iteration
// that can fail to converge.
double distance_to_ellipse_first_quadrant(double e0, double e1, double y0, double y1) {
  if (y1 > 0.0) {
    if (y0 > 0.0) {
      const double z0 = y0 / e0;
      const double z1 = y1 / e1;
      const double g = z0 * z0 + z1 * z1 - 1.0;
      if (g == 0.0) return 0.0;
      const double r0 = (e0 / e1) * (e0 / e1);
      const double n0 = r0 * z0;
      double s0 = z1 - 1.0;
      double s1 = g < 0.0 ? 0.0 : std::hypot(n0, z1) - 1.0;
      double s = 0.0;
      for (int it = 0; it < 200; ++it) {
        s = 0.5 * (s0 + s1);
        if (s == s0 || s == s1) break;
        const double ratio0 = n0 / (s + r0);
        const double ratio1 = z1 / (s + 1.0);
        const double gs = ratio0 * ratio0 + ratio1 * ratio1 - 1.0;
        if (gs > 0.0) {
          s0 = s;
        } else if (gs < 0.0) {
          s1 = s;
        } else {
          break;
        }
      }
      const double x0 = r0 * y0 / (s + r0);
      const double x1 = y1 / (s + 1.0);
      return std::hypot(x0 - y0, x1 - y1);
    }
    return std::abs(y1 - e1);
  }
  const double numer0 = e0 * y0;
  const double denom0 = e0 * e0 - e1 * e1;
  if (numer0 < denom0) {
    const double xde0 = numer0 / denom0;
    const double x0 = e0 * xde0;
    const double x1 = e1 * std::sqrt(1.0 - xde0 * xde0);
    return std::hypot(x0 - y0, x1);
  }
  return std::abs(y0 - e0);
}

double distance_to_polyline(glm::dvec2 p, const std::vector<glm::dvec2>& pts) {
  double d = INFINITY;
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) d = std::min(d, distance_to_segment(p, pts[k], pts[k + 1]));
  return d;
}

// Depth of a point inside a polyline region (the points within r of the
// polyline): its distance to the region's boundary, capped at `limit`.
// Inside one straight strip this is r - dist; at a bend, or where the line
// crosses itself, another arm covers the point and it lies deeper. It is the
// distance to the nearest point where dist(., polyline) reaches r: the first
// exit along the best direction, found by sphere tracing along 64 rays (the
// distance to a polyline is 1-Lipschitz, so a step of r - dist never passes
// the exit) and refined by golden-section search around the best ray.
double polyline_depth_mm(glm::dvec2 p, const std::vector<glm::dvec2>& pts, double r, double limit) {
  // The common case first: the point straight out from the nearest point of
  // the polyline, at distance r from it, is uncovered. Then it is on the
  // boundary and no boundary point is nearer (the nearest strip is convex
  // and part of the region), so the depth is r - dist.
  double f0 = INFINITY;
  glm::dvec2 q(0.0);
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
    const glm::dvec2 a = pts[k], ab = pts[k + 1] - pts[k];
    const double len2 = glm::dot(ab, ab);
    const double t = len2 > 0.0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
    const glm::dvec2 near = a + t * ab;
    const double d = glm::length(p - near);
    if (d < f0) {
      f0 = d;
      q = near;
    }
  }
  if (f0 > 1e-9) {
    const glm::dvec2 y = q + r * (p - q) / f0;
    if (distance_to_polyline(y, pts) >= r * (1.0 - 1e-9)) return std::min(limit, r - f0);
  }
  auto exit_along = [&](double theta) {
    const glm::dvec2 u(std::cos(theta), std::sin(theta));
    double t = 0.0;
    for (int it = 0; it < 400; ++it) {
      const double step = r - distance_to_polyline(p + t * u, pts);
      if (step <= 1e-10) return t;
      t += step;
      if (t >= limit) return limit;
    }
    return t;
  };
  constexpr int kRays = 64;
  double best = INFINITY, best_theta = 0.0;
  for (int k = 0; k < kRays; ++k) {
    const double theta = 2.0 * M_PI * k / kRays;
    const double t = exit_along(theta);
    if (t < best) {
      best = t;
      best_theta = theta;
    }
  }
  if (best >= limit) return limit;
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = best_theta - 2.0 * M_PI / kRays, b = best_theta + 2.0 * M_PI / kRays;
  double x1 = b - g * (b - a), x2 = a + g * (b - a);
  double f1 = exit_along(x1), f2 = exit_along(x2);
  for (int it = 0; it < 40; ++it) {
    if (f1 < f2) {
      b = x2; x2 = x1; f2 = f1; x1 = b - g * (b - a); f1 = exit_along(x1);
    } else {
      a = x1; x1 = x2; f1 = f2; x2 = a + g * (b - a); f2 = exit_along(x2);
    }
  }
  return std::min({best, f1, f2});
}

bool inside_polygon_even_odd(glm::dvec2 p, const std::vector<glm::dvec2>& pts) {
  bool inside = false;
  for (std::size_t i = 0, j = pts.size() - 1; i < pts.size(); j = i++) {
    const glm::dvec2 a = pts[i];
    const glm::dvec2 b = pts[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) {
      inside = !inside;
    }
  }
  return inside;
}

// The image's grey value at a lens point: bilinear between pixel centres,
// clamped to the edge pixels inside the square, 0 outside it (eye-model.md 2).
// Written out here rather than through OpenImageIO's per-call interppixel,
// because truth maps sample it millions of times.
double sample_image(const GreyImage& img, double extent_mm, glm::dvec2 p) {
  const double half = 0.5 * extent_mm;
  if (p.x < -half || p.x > half || p.y < -half || p.y > half) return 0.0;
  const double fx = (p.x + half) / extent_mm * img.width - 0.5;   // pixel-centre coordinates
  const double fy = (half - p.y) / extent_mm * img.height - 0.5;  // row 0 at the top (+y)
  const double cx = std::clamp(fx, 0.0, static_cast<double>(img.width - 1));
  const double cy = std::clamp(fy, 0.0, static_cast<double>(img.height - 1));
  const int x0 = static_cast<int>(std::floor(cx));
  const int y0 = static_cast<int>(std::floor(cy));
  const int x1 = std::min(x0 + 1, img.width - 1);
  const int y1 = std::min(y0 + 1, img.height - 1);
  const double tx = cx - x0;
  const double ty = cy - y0;
  auto at = [&](int x, int y) { return static_cast<double>(img.grey[static_cast<std::size_t>(y) * img.width + x]); };
  const double top = at(x0, y0) * (1.0 - tx) + at(x1, y0) * tx;
  const double bottom = at(x0, y1) * (1.0 - tx) + at(x1, y1) * tx;
  return std::clamp(top * (1.0 - ty) + bottom * ty, 0.0, 1.0);
}

}  // namespace

double Region::signed_distance_mm(glm::dvec2 p) const {
  switch (shape) {
    case Shape::kEllipse: {
      const double a = glm::radians(angle_deg);
      const glm::dvec2 d = p - center_mm;
      // Into the frame where radii_mm[0] lies along +x.
      const double lx = d.x * std::cos(a) + d.y * std::sin(a);
      const double ly = -d.x * std::sin(a) + d.y * std::cos(a);
      double e0 = radii_mm.x, e1 = radii_mm.y, y0 = std::abs(lx), y1 = std::abs(ly);
      if (e0 < e1) {
        std::swap(e0, e1);
        std::swap(y0, y1);
      }
      const double rho2 = (y0 / e0) * (y0 / e0) + (y1 / e1) * (y1 / e1);
      const double dist = distance_to_ellipse_first_quadrant(e0, e1, y0, y1);
      return rho2 < 1.0 ? -dist : dist;
    }
    case Shape::kRing: {
      const double r = glm::length(p - center_mm);
      return std::max(r - outer_radius_mm, inner_radius_mm - r);
    }
    case Shape::kPolyline: {
      const double d = distance_to_polyline(p, points_mm) - 0.5 * width_mm;
      return d >= 0.0 ? d : -polyline_depth_mm(p, points_mm, 0.5 * width_mm, width_mm);
    }
    case Shape::kPolygon: {
      double d = INFINITY;
      for (std::size_t k = 0; k < points_mm.size(); ++k) {
        d = std::min(d, distance_to_segment(p, points_mm[k], points_mm[(k + 1) % points_mm.size()]));
      }
      return inside_polygon_even_odd(p, points_mm) ? -d : d;
    }
    case Shape::kImage:
    case Shape::kUniform:
      break;
  }
  return 0.0;
}

double Region::strength(glm::dvec2 p) const {
  if (shape == Shape::kUniform) return 1.0;
  if (shape == Shape::kImage) return sample_image(*image, extent_mm, p);
  if (shape == Shape::kEllipse) {
    // A cheap exit far from the boundary: the scaled ellipse through p lies at
    // least |rho - 1| * minor radius from the boundary.
    const double a = glm::radians(angle_deg);
    const glm::dvec2 d = p - center_mm;
    const double lx = (d.x * std::cos(a) + d.y * std::sin(a)) / radii_mm.x;
    const double ly = (-d.x * std::sin(a) + d.y * std::cos(a)) / radii_mm.y;
    const double rho = std::sqrt(lx * lx + ly * ly);
    const double bound = std::abs(rho - 1.0) * std::min(radii_mm.x, radii_mm.y);
    if (bound > 0.5 * edge_mm) return rho < 1.0 ? 1.0 : 0.0;
  }
  if (shape == Shape::kPolyline) {
    // Outside, and to a depth of r - dist inside, the distance is exact and
    // cheap; only a point in the soft band needs the true depth.
    const double bound = distance_to_polyline(p, points_mm) - 0.5 * width_mm;
    if (bound >= 0.0) return edge_mm == 0.0 ? 0.0 : std::clamp(0.5 - bound / edge_mm, 0.0, 1.0);
    if (edge_mm == 0.0 || bound <= -0.5 * edge_mm) return 1.0;
    const double depth = polyline_depth_mm(p, points_mm, 0.5 * width_mm, 0.5 * edge_mm);
    return std::clamp(0.5 + depth / edge_mm, 0.0, 1.0);
  }
  const double dist = signed_distance_mm(p);
  if (edge_mm == 0.0) return dist < 0.0 ? 1.0 : 0.0;
  return std::clamp(0.5 - dist / edge_mm, 0.0, 1.0);
}

std::optional<double> Region::constant_strength_over_disk(glm::dvec2 c, double radius_mm) const {
  if (shape == Shape::kUniform) return 1.0;
  if (shape == Shape::kImage) {
    const double half = 0.5 * extent_mm;
    if (c.x + radius_mm < -half || c.x - radius_mm > half || c.y + radius_mm < -half || c.y - radius_mm > half) return 0.0;
    return std::nullopt;
  }
  // Signed distances are 1-Lipschitz: a disk farther than its radius plus half
  // the edge from the boundary sees one strength throughout. (For a polyline
  // the cheap bound r - dist under-estimates the depth, which is safe.)
  const double d = shape == Shape::kPolyline ? distance_to_polyline(c, points_mm) - 0.5 * width_mm : signed_distance_mm(c);
  const double margin = radius_mm + 0.5 * edge_mm;
  if (d > margin) return 0.0;
  if (d < -margin) return 1.0;
  return std::nullopt;
}

}  // namespace catra
