// The camera observer (observers/camera_observer.h): its tracing against the
// footprint means, and each rule on lenses whose answer is plain.
#include <cmath>

#include <gtest/gtest.h>

#include "engine/optics/geometry.h"
#include "engine/optics/prototype.h"
#include "observers/camera_observer.h"
#include "observers/lens_field.h"
#include "tests/test_support.h"

namespace catra {
namespace {

Eye uniform_eye(double t0, double s0, double sigma_deg, double pupil_mm = 2.0) {
  Eye eye;
  eye.name = "uniform";
  eye.pupil_radius_mm = pupil_mm;
  if (t0 < 1.0 || s0 > 0.0) {
    Region r;
    r.shape = Shape::kUniform;
    r.transmission = t0;
    r.scatter = s0;
    r.scatter_sigma_deg = sigma_deg;
    eye.regions.push_back(r);
  }
  return eye;
}

Presented scan_at(const Prototype& p, glm::dvec2 lens_mm, double luminance = 1.0) {
  Presented pr;
  pr.stimulus.task = Task::kScan;
  pr.stimulus.luminance_rel = luminance;
  pr.lens_xy_mm = lens_mm;
  pr.beam_radius_mm = beam_radius_mm(p, 0);
  return pr;
}

int count_yes(CameraObserver& cam, const Presented& pr, int n, int from = 0) {
  int yes = 0;
  for (int k = 0; k < n; ++k) yes += cam.respond(pr, from + k).yes ? 1 : 0;
  return yes;
}

TEST(CameraObserver, TracingAgreesWithTheFootprintMeans) {
  // At least 10 samples across the footprint, point fields: the mean
  // transmission of a beam over an opacity's edge is the footprint mean's
  // to within the sampling.
  const Eye eye = default_eye();
  const Prototype p = *builtin_prototype("dual_lcd");
  CameraObserver cam(eye, p, 1);
  const double rb = beam_radius_mm(p, 0);
  for (glm::dvec2 at : {glm::dvec2(0.0, 0.0), glm::dvec2(0.9, 0.3), glm::dvec2(-0.6, 0.4)}) {
    const auto light = cam.trace(at, rb, false);
    const glm::dvec2 real = real_from_nominal_mm(at, eye.cornea_to_lens_mm, eye.axial_length_mm);
    const Footprint f = footprint_means(eye, real, rb);
    double s = 0.0;
    for (const auto& [w, sigma] : light.lobes) s += w;
    EXPECT_NEAR(light.direct, f.T, 0.02) << at.x << "," << at.y;
    EXPECT_NEAR(s, f.S, 0.02) << at.x << "," << at.y;
  }
}

TEST(CameraObserver, ScanFadesWhereTheLensTakesLightAndNotWhereItIsClear) {
  const Prototype p = *builtin_prototype("dual_lcd");
  CameraObserver clear(uniform_eye(1.0, 0.0, 0.0), p, 2);
  EXPECT_EQ(count_yes(clear, scan_at(p, {0.0, 0.0}), 100), 0);
  EXPECT_EQ(count_yes(clear, scan_at(p, {0.3, -0.5}, 0.2), 100), 0);  // dim but clear
  // Beyond the pupil the iris takes it all.
  EXPECT_EQ(count_yes(clear, scan_at(p, {2.6, 0.0}), 100), 100);
  // Half the light taken, none scattered: faded (threshold 0.3).
  CameraObserver dark(uniform_eye(0.5, 0.0, 0.0), p, 3);
  EXPECT_EQ(count_yes(dark, scan_at(p, {0.0, 0.0}), 100), 100);
  // 10% taken: clear.
  CameraObserver light(uniform_eye(0.9, 0.0, 0.0), p, 4);
  EXPECT_EQ(count_yes(light, scan_at(p, {0.0, 0.0}), 100), 0);
  // Example eye e4: its dense posterior subcapsular opacity fades the dot.
  auto e4 = load_eye_file(test::eye_path("e4-psc"));
  ASSERT_TRUE(e4.ok());
  CameraObserver psc(e4.value(), p, 5);
  EXPECT_EQ(count_yes(psc, scan_at(p, {0.1, -0.1}), 50), 50);
}

TEST(CameraObserver, BrighterDotWinsTheBrightnessMatch) {
  const Prototype p = *builtin_prototype("dual_lcd");
  CameraObserver cam(uniform_eye(1.0, 0.0, 0.0), p, 6);
  Presented pr;
  pr.stimulus.task = Task::kBrightness;
  pr.beam_radius_mm = pr.reference_beam_radius_mm = beam_radius_mm(p, 0);
  pr.lens_xy_mm = {0.5, 0.0};
  pr.reference_lens_xy_mm = {-0.5, 0.0};
  pr.stimulus.luminance_rel = 0.6;
  pr.stimulus.reference_luminance_rel = 0.5;
  EXPECT_EQ(count_yes(cam, pr, 100), 100);
  pr.stimulus.luminance_rel = 0.4;
  EXPECT_EQ(count_yes(cam, pr, 100), 0);
}

TEST(CameraObserver, ReadsTheLandoltCWhenItHasContrast) {
  const Prototype p = *builtin_prototype("dual_lcd");
  CameraObserver cam(uniform_eye(1.0, 0.0, 0.0), p, 7);
  Presented pr;
  pr.stimulus.task = Task::kContrast;
  pr.beam_radius_mm = beam_radius_mm(p, 0);
  pr.stimulus.contrast = 0.3;
  for (int k = 0; k < 40; ++k) {
    pr.stimulus.orientation = k % 4;
    EXPECT_EQ(cam.respond(pr, k).orientation, k % 4);
  }
  // No contrast: the answers are the noise's, near chance.
  pr.stimulus.contrast = 0.0;
  int right = 0;
  for (int k = 0; k < 200; ++k) {
    pr.stimulus.orientation = k % 4;
    right += cam.respond(pr, 100 + k).orientation == k % 4 ? 1 : 0;
  }
  EXPECT_GT(right, 25);  // binomial(200, 1/4): mean 50, SD 6.1; 4 SD either side
  EXPECT_LT(right, 75);
}

// The contrast rule's templates are made once per orientation count and
// kept: an observer that has answered with 8 orientations, then 4, then 8
// answers each trial as an observer new to it does (the answer depends on the
// trial alone). A contrast of 0.1% (the camera reads the C every time at
// 0.4%), so that the answers differ from trial to trial.
TEST(CameraObserver, ContrastAnswersDoNotDependOnTheTrialsBefore) {
  const Prototype p = *builtin_prototype("dual_lcd");
  const Eye eye = uniform_eye(0.7, 0.1, 1.0);
  CameraObserver seasoned(eye, p, 11);
  Presented pr;
  pr.stimulus.task = Task::kContrast;
  pr.beam_radius_mm = beam_radius_mm(p, 0);
  pr.stimulus.contrast = 0.0003;
  int right = 0;
  for (int k = 0; k < 36; ++k) {
    pr.stimulus.n_orientations = (k / 12) % 2 == 0 ? 8 : 4;
    pr.stimulus.orientation = (5 * k) % pr.stimulus.n_orientations;
    const Response answer = seasoned.respond(pr, k);
    CameraObserver fresh(eye, p, 11);
    EXPECT_EQ(fresh.respond(pr, k).orientation, answer.orientation) << "trial " << k;
    right += answer.yes ? 1 : 0;
  }
  EXPECT_GT(right, 0);   // the test is not of a letter never read ...
  EXPECT_LT(right, 36);  // ... nor of one always read
}

TEST(CameraObserver, PsfMatchComparesHaloShareAndWidth) {
  const Prototype p = *builtin_prototype("dual_lcd");
  CameraObserver cam(uniform_eye(0.5, 0.4, 1.0), p, 8);  // beta = 0.4 / 0.9 = 0.44, sigma 1 deg
  Presented pr;
  pr.stimulus.task = Task::kPsf;
  pr.beam_radius_mm = beam_radius_mm(p, 0);
  pr.stimulus.luminance_rel = 1.0;
  auto ask = [&](double beta, double sigma, int k) {
    pr.stimulus.model_beta = beta;
    pr.stimulus.model_sigma_deg = sigma;
    return cam.respond(pr, k);
  };
  for (int k = 0; k < 10; ++k) {
    const Response stronger_wider = ask(0.8, 2.0, k);
    EXPECT_TRUE(stronger_wider.yes);
    EXPECT_TRUE(stronger_wider.yes2);
    const Response weaker_narrower = ask(0.1, 0.5, 100 + k);
    EXPECT_FALSE(weaker_narrower.yes);
    EXPECT_FALSE(weaker_narrower.yes2);
  }
}

TEST(CameraObserver, ReplayRebuildsTheAnswers) {
  const Prototype p = *builtin_prototype("phone");
  CameraObserver a(default_eye(), p, 9);
  std::vector<Trial> trials;
  for (int k = 0; k < 30; ++k) {
    Trial t;
    t.index = k;
    t.presented = scan_at(p, {0.1 * (k % 7) - 0.3, 0.05 * k - 0.7});
    t.response = a.respond(t.presented, k);
    trials.push_back(t);
  }
  CameraObserver b(default_eye(), p, 9);
  for (const Trial& t : trials) EXPECT_TRUE(b.replay(t).ok());
  EXPECT_DOUBLE_EQ(a.session_time_s(), b.session_time_s());
  // A changed answer is caught.
  Trial changed = trials[3];
  changed.response.yes = !changed.response.yes;
  CameraObserver c(default_eye(), p, 9);
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(c.replay(trials[static_cast<std::size_t>(k)]).ok());
  EXPECT_FALSE(c.replay(changed).ok());
}

}  // namespace
}  // namespace catra
