// The standard simulated observer (eye-model.md section 6): simulated response
// rates against the section's formulas, by a chi-squared goodness-of-fit test
// over many draws for each task (fixed seeds, so the test is deterministic;
// the 0.999 quantile bounds the chance of a false alarm for a correct model).
// The expected probabilities are computed here from the formulas, not taken
// from the observer's own `model()`.
#include <cmath>
#include <vector>

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>
#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "engine/optics/geometry.h"
#include "observers/eye.h"
#include "observers/eye_toml.h"
#include "observers/lens_field.h"
#include "observers/standard_observer.h"

namespace catra {
namespace {

double Phi(double z) { return boost::math::cdf(boost::math::normal_distribution<double>(), z); }

Eye eye_from(const std::string& toml) {
  auto e = parse_eye_toml(toml, "test.toml", ".");
  EXPECT_TRUE(e.ok()) << (e.ok() ? "" : e.error().message);
  return e.value();
}

// An eye with a soft-edged half-plane opacity over x < 0.3 and a uniform haze.
const char* kEye = R"(
[optics]
pupil_radius_mm = 2.0
[[opacity]]
shape = "polygon"
points_mm = [[-9, -9], [0.3, -9], [0.3, 9], [-9, 9]]
edge_mm = 0.4
transmission = 0.4
scatter = 0.4
scatter_sigma_deg = 1.2
[observer]
lapse_rate = 0.04
)";

struct Config {
  Presented presented;
  std::vector<double> p;  // expected probability of each category (after lapses)
};

// Category of a response: binary tasks 0/1; PSF 2 bits; contrast the orientation.
int category(Task task, const Response& r) {
  if (task == Task::kPsf) return (r.yes ? 1 : 0) + (r.yes2 ? 2 : 0);
  if (task == Task::kContrast) return r.orientation;
  return r.yes ? 1 : 0;
}

void expect_rates(StandardObserver& obs, const std::vector<Config>& configs, int draws) {
  double chi2 = 0.0;
  int df = 0;
  int index = 0;
  for (const Config& c : configs) {
    std::vector<int> counts(c.p.size(), 0);
    for (int k = 0; k < draws; ++k) ++counts[category(c.presented.stimulus.task, obs.respond(c.presented, index++))];
    for (std::size_t j = 0; j < c.p.size(); ++j) {
      const double e = draws * c.p[j];
      if (e > 0) chi2 += (counts[j] - e) * (counts[j] - e) / e;
      else EXPECT_EQ(counts[j], 0);
    }
    df += static_cast<int>(c.p.size()) - 1;
  }
  const double limit = boost::math::quantile(boost::math::chi_squared_distribution<double>(df), 0.999);
  EXPECT_LT(chi2, limit) << "chi-squared " << chi2 << " on " << df << " degrees of freedom";
}

std::vector<double> binary(double p_yes, double lapse) {
  const double p = (1 - lapse) * p_yes + lapse * 0.5;
  return {1 - p, p};
}

class ObserverRates : public ::testing::Test {
 protected:
  Prototype proto_ = *builtin_prototype("phone");
  Eye eye_ = eye_from(kEye);
  double lapse_ = 0.04;
  Presented dot(glm::dvec2 xy, Task task) {
    Presented p;
    p.stimulus.task = task;
    p.stimulus.cell = pixel_from_lens(proto_, xy);
    p.lens_xy_mm = lens_from_pixel_mm(proto_, p.stimulus.cell);
    p.beam_radius_mm = beam_radius_mm(proto_);
    p.reference_beam_radius_mm = beam_radius_mm(proto_);
    return p;
  }
  // T + S kappa and beta, Sigma at a nominal position (default eye: real = nominal).
  Footprint fp(glm::dvec2 xy) { return footprint_means(eye_, xy, beam_radius_mm(proto_)); }
  // A brightness match of the test at full white against the reference at `ratio`.
  Presented match(glm::dvec2 test_xy, glm::dvec2 ref_xy, double ratio) {
    Presented p = dot(test_xy, Task::kBrightness);
    p.stimulus.reference_cell = pixel_from_lens(proto_, ref_xy);
    p.reference_lens_xy_mm = lens_from_pixel_mm(proto_, p.stimulus.reference_cell);
    p.stimulus.luminance_rel = 1.0;
    p.stimulus.reference_luminance_rel = ratio;
    return p;
  }
  // B = L eta(r) (T + S kappa) of section 6, with rho = 0.05 (phi = 1 here).
  double perceived(glm::dvec2 xy, double L) {
    const Footprint f = fp(xy);
    return L * std::pow(10.0, -0.05 * glm::dot(xy, xy)) * (f.T + f.S * kappa(f.Sigma_deg));
  }
};

TEST_F(ObserverRates, Pupil) {
  StandardObserver obs(eye_, proto_, 101);
  std::vector<Config> configs;
  for (double r : {1.7, 1.9, 1.97, 2.0, 2.05, 2.2}) {
    Presented p;
    p.stimulus.task = Task::kPupil;
    p.stimulus.ring_radius_mm = r;
    configs.push_back({p, binary(Phi((2.0 - r) / 0.1), lapse_)});
  }
  expect_rates(obs, configs, 3000);
}

TEST_F(ObserverRates, Scan) {
  StandardObserver obs(eye_, proto_, 102);
  std::vector<Config> configs;
  // Across the soft edge, and at the pupil's edge where the iris clips the beam.
  for (glm::dvec2 xy : {glm::dvec2(-0.5, 0), glm::dvec2(0.1, 0.4), glm::dvec2(0.3, 0), glm::dvec2(0.55, 0),
                        glm::dvec2(1.0, 0), glm::dvec2(1.97, 0.0), glm::dvec2(0.0, -1.99)}) {
    Presented p = dot(xy, Task::kScan);
    const Footprint f = fp(p.lens_xy_mm);
    const double phi = disk_overlap_area(p.beam_radius_mm, 2.0, glm::length(p.lens_xy_mm)) /
                       (M_PI * p.beam_radius_mm * p.beam_radius_mm);
    const double delta = 1.0 - phi * (f.T + f.S * kappa(f.Sigma_deg));
    configs.push_back({p, binary(Phi((delta - 0.3) / 0.08), lapse_)});
  }
  expect_rates(obs, configs, 3000);
}

TEST_F(ObserverRates, BrightnessMatchSeesStilesCrawfordInFull) {
  StandardObserver obs(eye_, proto_, 103);
  std::vector<Config> configs;
  const glm::dvec2 test_xy(-0.6, 0.2), ref_xy(1.5, -0.4);
  for (double ratio : {0.4, 0.5, 0.6, 0.7, 0.9}) {
    const Presented p = match(test_xy, ref_xy, ratio);
    const double z = std::log(perceived(p.lens_xy_mm, 1.0) / perceived(p.reference_lens_xy_mm, ratio)) / 0.08;
    configs.push_back({p, binary(Phi(z), lapse_)});
  }
  expect_rates(obs, configs, 3000);
}

TEST_F(ObserverRates, ContrastWithFourOrientations) {
  StandardObserver obs(eye_, proto_, 104);
  std::vector<Config> configs;
  for (double c : {0.03, 0.08, 0.12, 0.2}) {
    for (glm::dvec2 xy : {glm::dvec2(-1.0, 0.0), glm::dvec2(1.2, 0.3)}) {
      Presented p = dot(xy, Task::kContrast);
      p.stimulus.contrast = c;
      p.stimulus.orientation = 2;
      p.stimulus.n_orientations = 4;
      const Footprint f = fp(p.lens_xy_mm);
      const double beta = f.S / (f.T + f.S);
      const double cr = c * (1 - beta);
      const double pc = 0.25 + 0.75 * (1 - std::exp(-std::pow(cr / 0.05, 3.5)));
      const double correct = (1 - lapse_) * pc + lapse_ / 4;
      const double wrong = (1 - lapse_) * (1 - pc) / 3 + lapse_ / 4;
      configs.push_back({p, {wrong, wrong, correct, wrong}});
    }
  }
  expect_rates(obs, configs, 3000);
}

TEST_F(ObserverRates, PsfMatchTwoAnswers) {
  StandardObserver obs(eye_, proto_, 105);
  std::vector<Config> configs;
  const Presented base = dot({-1.0, 0.0}, Task::kPsf);
  const Footprint f = fp(base.lens_xy_mm);
  const double beta = f.S / (f.T + f.S);
  for (double b : {beta - 0.05, beta, beta + 0.08}) {
    for (double s : {0.8, 1.2, 1.6, 3.0}) {
      Presented p = base;
      p.stimulus.model_beta = b;
      p.stimulus.model_sigma_deg = s;
      const double ps = Phi((b - beta) / 0.05);
      const double pw = Phi((std::log(std::min(s, 2.5)) - std::log(std::min(f.Sigma_deg, 2.5))) / 0.15);
      std::vector<double> cats(4);
      for (int k = 0; k < 4; ++k) {
        const double a = (k & 1) ? ps : 1 - ps;
        const double w = (k & 2) ? pw : 1 - pw;
        cats[k] = (1 - lapse_) * a * w + lapse_ / 4;
      }
      configs.push_back({p, cats});
    }
  }
  expect_rates(obs, configs, 2000);
}

TEST_F(ObserverRates, QuantisedLuminanceIsWhatCounts) {
  // The observer reads the Presented's luminance: two presentations that
  // differ only in the shown luminance give the formula's two rates.
  StandardObserver obs(eye_, proto_, 106);
  Presented p = dot({-0.6, 0.2}, Task::kBrightness);
  p.stimulus.reference_cell = pixel_from_lens(proto_, {-0.6, 0.2});
  p.reference_lens_xy_mm = p.lens_xy_mm;
  p.stimulus.luminance_rel = 1.0;
  std::vector<Config> configs;
  for (double ratio : {0.96, 1.04}) {
    p.stimulus.reference_luminance_rel = ratio;
    configs.push_back({p, binary(Phi(std::log(1.0 / ratio) / 0.08), lapse_)});
  }
  expect_rates(obs, configs, 4000);
}

TEST(Observer, ResponseTimesAreLogNormalAndScanPassesCostTheDwell) {
  const Prototype proto = *builtin_prototype("phone");
  Eye eye = eye_from("[optics]\npupil_radius_mm = 2.0\n[observer]\nlapse_rate = 0.0\n");
  StandardObserver obs(eye, proto, 7);
  Presented pupil;
  pupil.stimulus.task = Task::kPupil;
  pupil.stimulus.ring_radius_mm = 1.0;
  const int n = 20000;
  double sum = 0, sum2 = 0;
  for (int k = 0; k < n; ++k) {
    const double t = obs.respond(pupil, k).response_time_s;
    sum += t;
    sum2 += t * t;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 1.2, 5 * 0.36 / std::sqrt(n));
  EXPECT_NEAR(sd / mean, 0.3, 0.015);
  EXPECT_NEAR(obs.session_time_s(), sum, 1e-6 * sum);
  // A clear scan position passes by itself after the dwell time.
  Presented scan;
  scan.stimulus.task = Task::kScan;
  scan.stimulus.dwell_s = 0.5;
  scan.beam_radius_mm = beam_radius_mm(proto);
  const Response r = obs.respond(scan, n);
  EXPECT_FALSE(r.yes);
  EXPECT_EQ(r.response_time_s, 0.5);
}

TEST(Observer, FatigueRaisesTheLapseRateToACap) {
  const Prototype proto = *builtin_prototype("phone");
  Eye eye = eye_from("[optics]\npupil_radius_mm = 2.0\n[observer]\nlapse_rate = 0.02\nfatigue_per_min = 0.1\n"
                     "response_time_s = 6.0\nresponse_time_cv = 0.0\n");
  StandardObserver obs(eye, proto, 8);
  EXPECT_DOUBLE_EQ(obs.current_lapse(), 0.02);
  Presented pupil;
  pupil.stimulus.task = Task::kPupil;
  pupil.stimulus.ring_radius_mm = 0.5;  // always seen but for lapses
  for (int k = 0; k < 10; ++k) obs.respond(pupil, k);  // one minute
  EXPECT_NEAR(obs.current_lapse(), 0.02 + 0.1, 1e-9);
  for (int k = 10; k < 100; ++k) obs.respond(pupil, k);
  EXPECT_DOUBLE_EQ(obs.current_lapse(), 0.5);
  // At the cap, half the lapses say "not seen": about a quarter of all answers.
  int unseen = 0;
  for (int k = 100; k < 4100; ++k) unseen += !obs.respond(pupil, k).yes;
  EXPECT_NEAR(unseen / 4000.0, 0.25, 5 * std::sqrt(0.25 * 0.75 / 4000));
}

TEST(Observer, DriftWalksAndRealignsAtTheThreshold) {
  const Prototype proto = *builtin_prototype("phone");
  Eye eye = eye_from("[optics]\npupil_radius_mm = 2.0\n[observer]\ndrift_mm_per_sqrt_min = 0.2\n"
                     "realign_threshold_mm = 0.3\nresponse_time_s = 1.5\nresponse_time_cv = 0.0\n");
  StandardObserver obs(eye, proto, 9);
  Presented pupil;
  pupil.stimulus.task = Task::kPupil;
  pupil.stimulus.ring_radius_mm = 0.5;
  int realigned = 0;
  double sum_sq_step = 0.0;
  int steps = 0;
  glm::dvec2 last = obs.offset_mm();
  for (int k = 0; k < 4000; ++k) {
    const Response r = obs.respond(pupil, k);
    EXPECT_LT(glm::length(obs.offset_mm()), 0.3);
    if (r.realigned) {
      ++realigned;
      EXPECT_EQ(obs.offset_mm(), glm::dvec2(0.0));
    } else if (k > 0) {
      const glm::dvec2 d = obs.offset_mm() - last;
      sum_sq_step += glm::dot(d, d);
      ++steps;
    }
    last = obs.offset_mm();
  }
  EXPECT_EQ(realigned, obs.realignments());
  EXPECT_GT(realigned, 10);
  // Per step, E|d|^2 = 2 drift^2 dt_min (two axes); steps that hit the threshold are censored.
  const double expected = 2 * 0.04 * (1.5 / 60.0);
  EXPECT_NEAR(sum_sq_step / steps, expected, 0.15 * expected);
}

TEST(Observer, StilesCrawfordAndPupilClipping) {
  const Prototype proto = *builtin_prototype("phone");
  Eye eye = eye_from("[optics]\npupil_radius_mm = 2.0\n");
  StandardObserver obs(eye, proto, 10);
  const double rb = beam_radius_mm(proto);
  EXPECT_NEAR(obs.relative_brightness({0, 0}, rb), 1.0, 1e-12);
  EXPECT_NEAR(obs.relative_brightness({1.5, 0}, rb), std::pow(10.0, -0.05 * 2.25), 1e-12);
  // At the pupil's edge about half the beam passes the iris.
  EXPECT_NEAR(obs.pupil_share({2.0, 0.0}, rb), 0.5, 0.02);
  EXPECT_DOUBLE_EQ(obs.pupil_share({2.2, 0.0}, rb), 0.0);
}

// Observer variants (observers/eye.h): each rate against its own formula,
// computed here.
TEST_F(ObserverRates, LogisticVariantHasTheProbitsSdAndHeavierTails) {
  Eye eye = eye_from(std::string(kEye) + "model = \"logistic\"\n");
  StandardObserver obs(eye, proto_, 111);
  std::vector<Config> configs;
  const double scale = M_PI / std::sqrt(3.0);
  for (glm::dvec2 xy : {glm::dvec2(-0.5, 0), glm::dvec2(0.3, 0), glm::dvec2(0.55, 0), glm::dvec2(1.0, 0)}) {
    Presented p = dot(xy, Task::kScan);
    const Footprint f = fp(p.lens_xy_mm);
    const double delta = 1.0 - (f.T + f.S * kappa(f.Sigma_deg));
    const double z = (delta - 0.3) / 0.08;
    configs.push_back({p, binary(1.0 / (1.0 + std::exp(-scale * z)), lapse_)});
  }
  expect_rates(obs, configs, 3000);
  // Two SDs out, the logistic says "faded" more often than the probit.
  const double z = 2.0;
  EXPECT_GT(1.0 - 1.0 / (1.0 + std::exp(-scale * z)), 1.0 - Phi(z));
}

TEST_F(ObserverRates, WeibullVariantScanKeepsThresholdAndSlope) {
  Eye eye = eye_from(std::string(kEye) + "model = \"weibull\"\n");
  StandardObserver obs(eye, proto_, 112);
  std::vector<Config> configs;
  const double k = 2.0 * 0.3 / (std::log(2.0) * 0.08 * std::sqrt(2.0 * M_PI));
  for (glm::dvec2 xy : {glm::dvec2(-0.5, 0), glm::dvec2(0.3, 0), glm::dvec2(0.55, 0), glm::dvec2(1.0, 0)}) {
    Presented p = dot(xy, Task::kScan);
    const Footprint f = fp(p.lens_xy_mm);
    const double delta = 1.0 - (f.T + f.S * kappa(f.Sigma_deg));
    const double pw = delta > 0 ? 1.0 - std::exp(-std::log(2.0) * std::pow(delta / 0.3, k)) : 0.0;
    configs.push_back({p, binary(pw, lapse_)});
  }
  expect_rates(obs, configs, 3000);
  // At threshold 1/2, and the slope there is the probit's (a central difference).
  auto weibull = [&](double d) { return 1.0 - std::exp(-std::log(2.0) * std::pow(d / 0.3, k)); };
  EXPECT_NEAR(weibull(0.3), 0.5, 1e-12);
  EXPECT_NEAR((weibull(0.3 + 1e-5) - weibull(0.3 - 1e-5)) / 2e-5, 1.0 / (0.08 * std::sqrt(2.0 * M_PI)), 1e-4);
}

TEST_F(ObserverRates, FirstBrighterBiasShiftsTheMatch) {
  Eye eye = eye_from(std::string(kEye) + "first_brighter_bias = 0.06\n");
  StandardObserver obs(eye, proto_, 113);
  std::vector<Config> configs;
  const glm::dvec2 test_xy(1.0, 0.2), ref_xy(-0.2, 1.0);  // both in the clear part
  for (double ratio : {0.8, 0.9, 1.0, 1.1}) {
    const Presented p = match(test_xy, ref_xy, ratio);
    const double z =
        (std::log(perceived(p.lens_xy_mm, 1.0) / perceived(p.reference_lens_xy_mm, ratio)) + 0.06) / 0.08;
    configs.push_back({p, binary(Phi(z), lapse_)});
  }
  expect_rates(obs, configs, 3000);
}

TEST(Observer, LatePressesLandOnTheNextScanPosition) {
  const Prototype proto = *builtin_prototype("phone");
  // Opaque everywhere left of x = 0: a dot there always fades; no lapses.
  const std::string base = R"(
[optics]
pupil_radius_mm = 2.0
[[opacity]]
shape = "polygon"
points_mm = [[-9, -9], [0, -9], [0, 9], [-9, 9]]
edge_mm = 0.01
transmission = 0.05
[observer]
lapse_rate = 0.0
)";
  auto scan = [&](double x) {
    Presented p;
    p.stimulus.task = Task::kScan;
    p.stimulus.cell = pixel_from_lens(proto, glm::dvec2(x, 0.0));
    p.lens_xy_mm = lens_from_pixel_mm(proto, p.stimulus.cell);
    p.beam_radius_mm = beam_radius_mm(proto);
    p.stimulus.dwell_s = 0.5;
    return p;
  };
  // Always late: the opaque position passes "clear" and the clear one after it is answered "faded".
  StandardObserver late(eye_from(base + "late_press_share = 1.0\n"), proto, 5);
  int k = 0;
  EXPECT_FALSE(late.respond(scan(-1.0), k++).yes);
  EXPECT_TRUE(late.respond(scan(1.0), k++).yes);
  EXPECT_FALSE(late.respond(scan(1.2), k++).yes);
  // A press pending when another task's trial comes is lost.
  EXPECT_FALSE(late.respond(scan(-1.0), k++).yes);
  Presented ring;
  ring.stimulus.task = Task::kPupil;
  ring.stimulus.ring_radius_mm = 1.0;
  late.respond(ring, k++);
  EXPECT_FALSE(late.respond(scan(1.0), k++).yes);
  // At a share of 0.3, about 30% of the opaque positions are passed.
  StandardObserver some(eye_from(base + "late_press_share = 0.3\n"), proto, 6);
  int passed = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    passed += !some.respond(scan(-1.0), k++).yes;
    some.respond(ring, k++);
  }
  const double se = std::sqrt(0.3 * 0.7 / n);
  EXPECT_NEAR(static_cast<double>(passed) / n, 0.3, 4.0 * se);
}

TEST(Observer, VariantKeysAreCheckedAndRoundTrip) {
  const std::string base = "[optics]\npupil_radius_mm = 2.0\n[observer]\n";
  auto bad = parse_eye_toml(base + "model = \"gumbel\"\n", "v.toml", ".");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("model"), std::string::npos);
  EXPECT_NE(bad.error().message.find("probit, logistic, weibull"), std::string::npos);
  EXPECT_FALSE(parse_eye_toml(base + "late_press_share = 1.5\n", "v.toml", ".").ok());
  EXPECT_FALSE(parse_eye_toml(base + "first_brighter_bias = 2\n", "v.toml", ".").ok());
  auto good = parse_eye_toml(base + "model = \"weibull\"\nlate_press_share = 0.25\nfirst_brighter_bias = -0.05\n",
                             "v.toml", ".");
  ASSERT_TRUE(good.ok()) << good.error().message;
  auto again = parse_eye_toml(eye_to_toml(good.value()), "again.toml", ".");
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_EQ(again->observer.model, PsychometricShape::kWeibull);
  EXPECT_EQ(again->observer.late_press_share, 0.25);
  EXPECT_EQ(again->observer.first_brighter_bias, -0.05);
}

TEST(Observer, DiskOverlapClosedForms) {
  EXPECT_NEAR(disk_overlap_area(1.0, 2.0, 0.5), M_PI, 1e-12);
  EXPECT_EQ(disk_overlap_area(1.0, 1.0, 2.0), 0.0);
  // Two unit disks one radius apart: 2 pi / 3 - sqrt(3) / 2.
  EXPECT_NEAR(disk_overlap_area(1.0, 1.0, 1.0), 2 * M_PI / 3 - std::sqrt(3.0) / 2, 1e-12);
}

TEST(Observer, ReplayRebuildsTheSameState) {
  const Prototype proto = *builtin_prototype("phone");
  Eye eye = eye_from(std::string(kEye) + "drift_mm_per_sqrt_min = 0.1\nfatigue_per_min = 0.05\nlate_press_share = 0.3\n");
  StandardObserver a(eye, proto, 11), b(eye, proto, 11);
  Presented p;
  p.stimulus.task = Task::kScan;
  p.beam_radius_mm = beam_radius_mm(proto);
  for (int k = 0; k < 300; ++k) {
    p.stimulus.cell = Cell{k % 13 - 6, k % 7 - 3};
    p.lens_xy_mm = lens_from_pixel_mm(proto, p.stimulus.cell);
    Trial t;
    t.index = k;
    t.presented = p;
    t.response = a.respond(p, k);
    ASSERT_TRUE(b.replay(t).ok());
  }
  EXPECT_EQ(a.session_time_s(), b.session_time_s());
  EXPECT_EQ(a.offset_mm(), b.offset_mm());
  // A logged answer this observer would not give is refused.
  Trial t;
  t.index = 300;
  t.presented = p;
  t.response = a.respond(p, 300);
  t.response.yes = !t.response.yes;
  EXPECT_FALSE(b.replay(t).ok());
}

}  // namespace
}  // namespace catra
