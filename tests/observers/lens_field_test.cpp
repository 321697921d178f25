// Lens fields, footprint means and truth maps against closed forms
// (eye-model.md sections 2-5).
#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <gtest/gtest.h>

#include "engine/optics/geometry.h"
#include "observers/eye.h"
#include "observers/lens_field.h"
#include "observers/truth_maps.h"

namespace catra {
namespace {

Eye eye_from(const std::string& toml) {
  auto e = parse_eye_toml(toml, "test.toml", ".");
  EXPECT_TRUE(e.ok()) << (e.ok() ? "" : e.error().message);
  return e.value();
}

const char* kOptics = "[optics]\npupil_radius_mm = 2.0\n";

TEST(LensField, ClearLens) {
  const Eye eye = eye_from(kOptics);
  const LensPoint p = lens_at(eye, {0.3, 0.1});
  EXPECT_EQ(p.t, 1.0);
  EXPECT_EQ(p.s, 0.0);
  EXPECT_EQ(p.sigma_deg, 0.0);
  const Footprint f = footprint_means(eye, {0, 0}, 0.3);
  EXPECT_EQ(attenuation(f), 0.0);
  EXPECT_EQ(psf_beta(f), 0.0);
}

TEST(LensField, UniformRegionIsItsParameters) {
  const Eye eye = eye_from(std::string(kOptics) +
                           "[[opacity]]\nshape = \"uniform\"\ntransmission = 0.6\nscatter = 0.25\nscatter_sigma_deg = 2.0\n");
  const Footprint f = footprint_means(eye, {0.4, -0.2}, 0.29);
  EXPECT_NEAR(f.T, 0.6, 1e-12);
  EXPECT_NEAR(f.S, 0.25, 1e-12);
  EXPECT_NEAR(f.Sigma_deg, 2.0, 1e-12);
  const double kap = 1.0 - std::exp(-0.25 * 0.25 / (2 * 4.0));
  EXPECT_NEAR(kappa(2.0), kap, 1e-15);
  EXPECT_NEAR(attenuation(f), 1.0 - (0.6 + 0.25 * kap), 1e-12);
  EXPECT_NEAR(psf_beta(f), 0.25 / 0.85, 1e-12);
}

TEST(LensField, OverlappingRegionsCompose) {
  // Section 3: t = t1 t2, s = (t1 + s1)(t2 + s2) - t, sigma^2 weighted by s_k / (t_k + s_k).
  const Eye eye = eye_from(std::string(kOptics) +
                           "[[opacity]]\nshape = \"uniform\"\ntransmission = 0.6\nscatter = 0.25\nscatter_sigma_deg = 2.0\n"
                           "[[opacity]]\nshape = \"uniform\"\ntransmission = 0.5\nscatter = 0.3\nscatter_sigma_deg = 1.0\n");
  const LensPoint p = lens_at(eye, {0, 0});
  EXPECT_NEAR(p.t, 0.30, 1e-12);
  EXPECT_NEAR(p.s, 0.85 * 0.8 - 0.30, 1e-12);
  const double w1 = 0.25 / 0.85, w2 = 0.3 / 0.8;
  EXPECT_NEAR(p.sigma_deg, std::sqrt((w1 * 4.0 + w2 * 1.0) / (w1 + w2)), 1e-12);
}

TEST(LensField, SoftAndHardEdges) {
  // A half-plane x < 0 as a large polygon; m = clamp(0.5 - d / edge, 0, 1).
  const std::string half = "[[opacity]]\nshape = \"polygon\"\npoints_mm = [[-50, -50], [0, -50], [0, 50], [-50, 50]]\n"
                           "transmission = 0.2\n";
  const Eye soft = eye_from(std::string(kOptics) + half + "edge_mm = 0.1\n");
  for (double x : {-0.2, -0.04, 0.0, 0.03, 0.2}) {
    const double m = std::clamp(0.5 - x / 0.1, 0.0, 1.0);
    EXPECT_NEAR(lens_at(soft, {x, 0.3}).t, 1.0 - m * 0.8, 1e-12) << x;
  }
  const Eye hard = eye_from(std::string(kOptics) + half + "edge_mm = 0.0\n");
  EXPECT_NEAR(lens_at(hard, {-1e-6, 0}).t, 0.2, 1e-15);
  EXPECT_EQ(lens_at(hard, {1e-6, 0}).t, 1.0);
  // A beam centred on a hard edge sees half of it: T = (1 + t0) / 2.
  EXPECT_NEAR(footprint_means(hard, {0.0, 0.1}, 0.29).T, 0.6, 0.003);
  // A chord: a beam whose centre is r/2 outside the edge covers
  // (theta - sin theta) / (2 pi) of it, theta = 2 acos(1/2).
  const double r = 0.29;
  const double theta = 2 * std::acos(0.5);
  const double share = (theta - std::sin(theta)) / (2 * M_PI);
  EXPECT_NEAR(footprint_means(hard, {r / 2, 0.0}, r).T, 1.0 - 0.8 * share, 0.003);
}

TEST(LensField, EllipseSignedDistance) {
  Region e;
  e.shape = Shape::kEllipse;
  e.center_mm = {0.3, -0.2};
  e.radii_mm = {0.6, 0.4};
  e.angle_deg = 0.0;
  EXPECT_NEAR(e.signed_distance_mm({0.3 + 1.0, -0.2}), 0.4, 1e-12);   // on the major axis, outside
  EXPECT_NEAR(e.signed_distance_mm({0.3, -0.2 + 0.9}), 0.5, 1e-12);   // on the minor axis, outside
  EXPECT_NEAR(e.signed_distance_mm({0.3, -0.2}), -0.4, 1e-12);        // centre: nearest is the minor vertex
  EXPECT_NEAR(e.signed_distance_mm({0.3 + 0.5, -0.2}), -0.1, 1e-12);
  // Rotation by 90 degrees swaps the axes.
  e.angle_deg = 90.0;
  EXPECT_NEAR(e.signed_distance_mm({0.3, -0.2 + 1.0}), 0.4, 1e-9);
  // A general point: the distance is attained at a boundary point whose
  // normal passes through it; check against dense sampling of the boundary.
  e.angle_deg = 20.0;
  const glm::dvec2 q(1.1, 0.5);
  double best = 1e9;
  for (int k = 0; k < 200000; ++k) {
    const double t = 2 * M_PI * k / 200000;
    const double a = glm::radians(20.0);
    const glm::dvec2 local(0.6 * std::cos(t), 0.4 * std::sin(t));
    const glm::dvec2 p = e.center_mm + glm::dvec2(local.x * std::cos(a) - local.y * std::sin(a),
                                                  local.x * std::sin(a) + local.y * std::cos(a));
    best = std::min(best, glm::length(p - q));
  }
  EXPECT_NEAR(e.signed_distance_mm(q), best, 1e-6);
}

TEST(LensField, RingPolylineDistances) {
  Region ring;
  ring.shape = Shape::kRing;
  ring.center_mm = {0, 0};
  ring.inner_radius_mm = 0.5;
  ring.outer_radius_mm = 1.0;
  EXPECT_NEAR(ring.signed_distance_mm({0.75, 0}), -0.25, 1e-12);
  EXPECT_NEAR(ring.signed_distance_mm({0.2, 0}), 0.3, 1e-12);
  EXPECT_NEAR(ring.signed_distance_mm({0, -1.4}), 0.4, 1e-12);
  Region line;
  line.shape = Shape::kPolyline;
  line.points_mm = {{-1, 0}, {1, 0}, {1, 1}};
  line.width_mm = 0.2;
  EXPECT_NEAR(line.signed_distance_mm({0, 0.05}), -0.05, 1e-12);
  EXPECT_NEAR(line.signed_distance_mm({-1.3, 0}), 0.2, 1e-12);   // past the open end
  EXPECT_NEAR(line.signed_distance_mm({1.5, 0.5}), 0.4, 1e-12);
}

TEST(LensField, PolylineDepthAtABendIsTheDistanceToTheWholeRegionsBoundary) {
  // An L of half-width 0.2: inside the bend, both arms cover the point, and
  // the nearest boundary point is the inner corner (-0.2, 0.2), not the edge
  // of the nearer arm (eye-model.md 2: d is the distance to the region's boundary).
  Region l;
  l.shape = Shape::kPolyline;
  l.points_mm = {{-1, 0}, {0, 0}, {0, 1}};
  l.width_mm = 0.4;
  EXPECT_NEAR(l.signed_distance_mm({-0.05, 0.05}), -std::sqrt(2 * 0.15 * 0.15), 1e-6);
  // On the outer side one arm decides: r - dist.
  EXPECT_NEAR(l.signed_distance_mm({0.05, 0.5}), -0.15, 1e-12);
  // A soft edge as wide as the strip: the strength follows the true depth.
  l.edge_mm = 0.5;
  EXPECT_NEAR(l.strength({-0.05, 0.05}), 0.5 + std::sqrt(2 * 0.15 * 0.15) / 0.5, 1e-6);
  EXPECT_NEAR(l.strength({0.05, 0.5}), 0.5 + 0.15 / 0.5, 1e-12);
}

TEST(LensField, PolygonEvenOdd) {
  // A pentagram's centre is outside under the even-odd rule.
  Region star;
  star.shape = Shape::kPolygon;
  for (int k = 0; k < 5; ++k) {
    const double a = M_PI / 2 + k * 4 * M_PI / 5;
    star.points_mm.push_back({std::cos(a), std::sin(a)});
  }
  star.edge_mm = 0.0;
  EXPECT_EQ(star.strength({0, 0}), 0.0);
  EXPECT_EQ(star.strength({0, 0.8}), 1.0);  // inside a point of the star
}

TEST(TruthMaps, CellsAreThoseInsideThePupilAtTheRealPosition) {
  const Prototype p = *builtin_prototype("phone");
  const Eye def = eye_from(kOptics);
  const MapSet m = truth_maps(def, p);
  EXPECT_EQ(m.cells.size(), cells_within_radius(p, 2.0).size());
  // An eye with the anatomical c = 3.6 mm: beams cross nearer the axis, so
  // more nominal cells fall inside the same pupil.
  const Eye deep = eye_from("[optics]\npupil_radius_mm = 2.0\ncornea_to_lens_mm = 3.6\n");
  const MapSet md = truth_maps(deep, p);
  const double scale = real_from_nominal_scale(3.6, 24.0);
  EXPECT_EQ(md.cells.size(), cells_within_radius(p, 2.0 / scale).size());
  EXPECT_GT(md.cells.size(), m.cells.size());
}

TEST(TruthMaps, MapsAndSummaryOfAnEllipse) {
  const Prototype p = *builtin_prototype("phone");
  const Eye eye = eye_from(std::string(kOptics) +
                           "[[opacity]]\nshape = \"ellipse\"\ncenter_mm = [0.5, 0.0]\nradii_mm = [0.5, 0.5]\nedge_mm = 0\n"
                           "transmission = 0.3\nscatter = 0.5\nscatter_sigma_deg = 1.0\n");
  const MapSet m = truth_maps(eye, p);
  const double kap = 1.0 - std::exp(-0.0625 / 2.0);
  const double a_inside = 1.0 - (0.3 + 0.5 * kap);
  int inside = 0;
  for (const CellMaps& c : m.cells) {
    const double d = glm::length(c.xy_mm - glm::dvec2(0.5, 0.0));
    if (d < 0.5 - 0.08) {  // footprint wholly inside
      ++inside;
      EXPECT_NEAR(c.attenuation->mean, a_inside, 1e-9);
      EXPECT_NEAR(c.psf_beta->mean, 0.5 / 0.8, 1e-9);
      EXPECT_NEAR(c.psf_sigma_deg->mean, 1.0, 1e-9);
      EXPECT_NEAR(c.contrast_threshold->mean, 0.05 / (1 - 0.625), 1e-9);
      EXPECT_EQ(c.p_opaque, 1.0);
    } else if (d > 0.5 + 0.08) {
      EXPECT_EQ(c.attenuation->mean, 0.0);
      EXPECT_EQ(c.p_opaque, 0.0);
      EXPECT_EQ(c.contrast_threshold->mean, 0.05);
    }
  }
  EXPECT_GT(inside, 20);
  // Area about pi r^2, centroid at the centre (by symmetry, exactly in y).
  EXPECT_NEAR(m.summary.opacity_area_mm2, M_PI * 0.25, 0.06);
  ASSERT_TRUE(m.summary.opacity_centroid_mm);
  EXPECT_NEAR(m.summary.opacity_centroid_mm->x, 0.5, 0.03);  // the lattice is not centred on the disk
  EXPECT_NEAR(m.summary.opacity_centroid_mm->y, 0.0, 1e-12);
  EXPECT_TRUE(m.summary.cataract_decision);
}

TEST(TruthMaps, OpacityCriterionIsAppliedToAttenuation) {
  const Prototype p = *builtin_prototype("dual_lcd");
  const Eye eye = eye_from(std::string(kOptics) +
                           "[[opacity]]\nshape = \"uniform\"\ntransmission = 0.75\n");
  EXPECT_TRUE(truth_maps(eye, p, 0.2).summary.cataract_decision);
  EXPECT_FALSE(truth_maps(eye, p, 0.3).summary.cataract_decision);
}

}  // namespace
}  // namespace catra
