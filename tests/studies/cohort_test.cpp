// Cohorts (studies/cohort.h): the draws are deterministic and per member;
// every member is a valid eye file that reads back to the same eye; the drawn
// types, ages, straylight and pupils follow the distributions and published
// figures the generator cites (checked here against those figures, not
// against the generator's own constants); observer_spread 0 gives the
// standard observer; density_scale raises attenuation; parse_cohort names
// every bad key.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include <boost/math/distributions/chi_squared.hpp>
#include <gtest/gtest.h>

#include "engine/core/config_table.h"
#include "observers/eye.h"
#include "observers/eye_toml.h"
#include "observers/lens_field.h"
#include "studies/cohort.h"

namespace catra {
namespace {

constexpr std::uint64_t kSeed = 20261214;

const std::vector<CataractType> kAllTypes = {
    CataractType::kNuclear, CataractType::kCortical, CataractType::kPosteriorSubcapsular, CataractType::kMixed,
    CataractType::kScratch, CataractType::kUniform,  CataractType::kHealthy};

// Every type, with unequal weights (total 10).
CohortSpec mixed_spec(int size) {
  CohortSpec spec;
  spec.size = size;
  spec.type_weights = {{CataractType::kNuclear, 3.0},  {CataractType::kCortical, 2.0},
                       {CataractType::kPosteriorSubcapsular, 1.0}, {CataractType::kMixed, 1.0},
                       {CataractType::kScratch, 0.5},  {CataractType::kUniform, 0.5},
                       {CataractType::kHealthy, 2.0}};
  return spec;
}

CohortSpec one_type_spec(CataractType type, int size) {
  CohortSpec spec;
  spec.size = size;
  spec.type_weights = {{type, 1.0}};
  return spec;
}

// Drawn once, shared by the statistical tests.
const std::vector<CohortMember>& big_mixed_cohort() {
  static const std::vector<CohortMember> members = draw_cohort(mixed_spec(3000), kSeed);
  return members;
}

const std::vector<CohortMember>& one_type_cohort(CataractType type) {
  static std::map<CataractType, std::vector<CohortMember>> cache;
  auto it = cache.find(type);
  if (it == cache.end()) it = cache.emplace(type, draw_cohort(one_type_spec(type, 2000), kSeed + 1)).first;
  return it->second;
}

std::string cohort_text(const std::vector<CohortMember>& members) {
  std::string out;
  for (const CohortMember& m : members) out += m.eye_toml;
  return out;
}

double mean_of(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}
double sd_of(const std::vector<double>& v) {
  const double m = mean_of(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}
double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void expect_same_eye(const Eye& a, const Eye& b, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.pupil_radius_mm, b.pupil_radius_mm);
  EXPECT_EQ(a.cornea_to_lens_mm, b.cornea_to_lens_mm);
  EXPECT_EQ(a.axial_length_mm, b.axial_length_mm);
  ASSERT_EQ(a.regions.size(), b.regions.size());
  for (std::size_t k = 0; k < a.regions.size(); ++k) {
    const Region& p = a.regions[k];
    const Region& q = b.regions[k];
    EXPECT_EQ(p.shape, q.shape);
    EXPECT_EQ(p.center_mm, q.center_mm);
    EXPECT_EQ(p.radii_mm, q.radii_mm);
    EXPECT_EQ(p.angle_deg, q.angle_deg);
    EXPECT_EQ(p.points_mm, q.points_mm);
    EXPECT_EQ(p.width_mm, q.width_mm);
    EXPECT_EQ(p.edge_mm, q.edge_mm);
    EXPECT_EQ(p.transmission, q.transmission);
    EXPECT_EQ(p.scatter, q.scatter);
    EXPECT_EQ(p.scatter_sigma_deg, q.scatter_sigma_deg);
  }
  const ObserverParams& o = a.observer;
  const ObserverParams& r = b.observer;
  EXPECT_EQ(o.lapse_rate, r.lapse_rate);
  EXPECT_EQ(o.fatigue_per_min, r.fatigue_per_min);
  EXPECT_EQ(o.pupil_judgment_sd_mm, r.pupil_judgment_sd_mm);
  EXPECT_EQ(o.fading_threshold, r.fading_threshold);
  EXPECT_EQ(o.fading_sd, r.fading_sd);
  EXPECT_EQ(o.weber_fraction, r.weber_fraction);
  EXPECT_EQ(o.contrast_threshold, r.contrast_threshold);
  EXPECT_EQ(o.contrast_slope, r.contrast_slope);
  EXPECT_EQ(o.psf_strength_sd, r.psf_strength_sd);
  EXPECT_EQ(o.psf_width_sd, r.psf_width_sd);
  EXPECT_EQ(o.fovea_radius_deg, r.fovea_radius_deg);
  EXPECT_EQ(o.stiles_crawford_rho, r.stiles_crawford_rho);
  EXPECT_EQ(o.drift_mm_per_sqrt_min, r.drift_mm_per_sqrt_min);
  EXPECT_EQ(o.realign_threshold_mm, r.realign_threshold_mm);
  EXPECT_EQ(o.response_time_s, r.response_time_s);
  EXPECT_EQ(o.response_time_cv, r.response_time_cv);
}

// ---------------------------------------------------------------------------

TEST(Cohort, TypeNamesRoundTrip) {
  for (CataractType t : kAllTypes) {
    const auto back = cataract_type_from_name(cataract_type_name(t));
    ASSERT_TRUE(back.has_value()) << cataract_type_name(t);
    EXPECT_EQ(*back, t);
  }
  EXPECT_STREQ(cataract_type_name(CataractType::kPosteriorSubcapsular), "posterior_subcapsular");
  EXPECT_FALSE(cataract_type_from_name("Nuclear").has_value());
  EXPECT_FALSE(cataract_type_from_name("psc").has_value());
}

TEST(Cohort, SameSeedSameCohortText) {
  const CohortSpec spec = mixed_spec(60);
  const std::string a = cohort_text(draw_cohort(spec, 7));
  const std::string b = cohort_text(draw_cohort(spec, 7));
  EXPECT_EQ(a, b);
  EXPECT_NE(a, cohort_text(draw_cohort(spec, 8)));
}

TEST(Cohort, MemberDependsOnlyOnSeedAndIndex) {
  const std::vector<CohortMember> small = draw_cohort(mixed_spec(5), 99);
  const std::vector<CohortMember> large = draw_cohort(mixed_spec(80), 99);
  ASSERT_EQ(small.size(), 5u);
  ASSERT_EQ(large.size(), 80u);
  for (std::size_t k = 0; k < small.size(); ++k) {
    EXPECT_EQ(small[k].eye_toml, large[k].eye_toml) << "member " << k;
    EXPECT_EQ(small[k].index, static_cast<int>(k));
  }
}

TEST(Cohort, EveryMemberIsAValidEyeFileThatReadsBackToTheSameEye) {
  const CohortSpec spec = mixed_spec(400);
  const std::vector<CohortMember> members = draw_cohort(spec, kSeed);
  for (const CohortMember& m : members) {
    SCOPED_TRACE(m.eye_toml);
    auto again = parse_eye_toml(m.eye_toml, "again.toml", ".");
    ASSERT_TRUE(again.ok()) << again.error().message;
    expect_same_eye(m.eye, again.value(), "the member's eye against its own text");
    // And through the eye-file writer: text -> eye -> text -> the same eye.
    auto written = parse_eye_toml(eye_to_toml(again.value()), "written.toml", ".");
    ASSERT_TRUE(written.ok()) << written.error().message;
    expect_same_eye(m.eye, written.value(), "written back by eye_to_toml");
  }
}

TEST(Cohort, HeaderNameAndIdSayWhoTheMemberIs) {
  const std::vector<CohortMember> members = draw_cohort(mixed_spec(40), 31);
  for (const CohortMember& m : members) {
    char id[64];
    std::snprintf(id, sizeof id, "m%03d-%s", m.index, cataract_type_name(m.type));
    EXPECT_EQ(m.id, id);
    EXPECT_EQ(m.eye.name, m.id);
    EXPECT_EQ(m.eye_toml.rfind("# ", 0), 0u) << "starts with a comment header";
    const std::string gen = "generated by catra's cohort generator, seed 31, member " + std::to_string(m.index);
    EXPECT_NE(m.eye_toml.find(gen), std::string::npos) << m.eye_toml;
    EXPECT_NE(m.eye_toml.find(cataract_type_name(m.type)), std::string::npos);
    char age[32];
    std::snprintf(age, sizeof age, "age %.1f years", m.age_years);
    EXPECT_NE(m.eye_toml.find(age), std::string::npos) << age << "\n" << m.eye_toml;
    EXPECT_NE(m.eye_toml.find("log(s) = "), std::string::npos);
    EXPECT_NE(m.eye_toml.find("name = \"" + m.id + "\""), std::string::npos);
  }
}

TEST(Cohort, ShapesFollowTheirType) {
  auto area = [](const Region& r) { return std::numbers::pi * r.radii_mm.x * r.radii_mm.y; };
  constexpr double kRound = 2e-3;  // geometry is written to 3 decimals
  for (CataractType type : kAllTypes) {
    SCOPED_TRACE(cataract_type_name(type));
    std::map<std::size_t, int> spoke_counts;
    std::vector<double> nuclear_areas;
    for (const CohortMember& m : one_type_cohort(type)) {
      ASSERT_EQ(m.type, type);
      const std::vector<Region>& rs = m.eye.regions;
      for (const Region& r : rs) {
        EXPECT_GE(r.transmission, 0.0);
        EXPECT_LE(r.transmission + r.scatter, 1.0 + 1e-12);
        EXPECT_GT(r.scatter, 0.0);
      }
      switch (type) {
        case CataractType::kNuclear:
          ASSERT_EQ(rs.size(), 1u);
          EXPECT_EQ(rs[0].shape, Shape::kEllipse);
          EXPECT_LE(std::hypot(rs[0].center_mm.x, rs[0].center_mm.y), 0.8 * std::sqrt(2.0) + kRound);
          EXPECT_GE(rs[0].edge_mm, 0.1 - kRound);
          EXPECT_LE(rs[0].edge_mm, 0.3 + kRound);
          EXPECT_GE(rs[0].scatter_sigma_deg, 1.2 - 0.01);
          EXPECT_LE(rs[0].scatter_sigma_deg, 2.0 + 0.01);
          nuclear_areas.push_back(area(rs[0]));
          break;
        case CataractType::kCortical:
          ASSERT_GE(rs.size(), 1u);
          ASSERT_LE(rs.size(), 3u);
          ++spoke_counts[rs.size()];
          for (const Region& r : rs) {
            EXPECT_EQ(r.shape, Shape::kPolyline);
            ASSERT_EQ(r.points_mm.size(), 3u);
            const double r_out = std::hypot(r.points_mm.front().x, r.points_mm.front().y);
            const double r_in = std::hypot(r.points_mm.back().x, r.points_mm.back().y);
            EXPECT_GT(r_out, r_in) << "spokes run from the periphery inward";
            EXPECT_GE(r_out, 2.2 - kRound);
            EXPECT_LE(r_in, 1.4 + kRound);
            EXPECT_GE(r.width_mm, 0.2 - kRound);
            EXPECT_LE(r.width_mm, 0.4 + kRound);
            EXPECT_GE(r.scatter_sigma_deg, 1.5 - 0.01);
            EXPECT_LE(r.scatter_sigma_deg, 2.5 + 0.01);
          }
          break;
        case CataractType::kPosteriorSubcapsular:
          ASSERT_EQ(rs.size(), 1u);
          EXPECT_EQ(rs[0].shape, Shape::kEllipse);
          EXPECT_GE(area(rs[0]), 0.3 - 0.01);
          EXPECT_LE(area(rs[0]), 1.0 + 0.01);
          EXPECT_GE(rs[0].scatter_sigma_deg, 0.8 - 0.01);
          EXPECT_LE(rs[0].scatter_sigma_deg, 1.2 + 0.01);
          break;
        case CataractType::kMixed:
          ASSERT_EQ(rs.size(), 2u);
          EXPECT_EQ(rs[0].shape, Shape::kEllipse);
          EXPECT_EQ(rs[1].shape, Shape::kPolyline);
          break;
        case CataractType::kScratch:
          ASSERT_EQ(rs.size(), 1u);
          EXPECT_EQ(rs[0].shape, Shape::kPolyline);
          EXPECT_EQ(rs[0].points_mm.size(), 4u);
          EXPECT_NEAR(rs[0].width_mm, 0.5, 0.05 + kRound);
          EXPECT_EQ(rs[0].edge_mm, 0.02);
          break;
        case CataractType::kUniform:
          ASSERT_EQ(rs.size(), 1u);
          EXPECT_EQ(rs[0].shape, Shape::kUniform);
          break;
        case CataractType::kHealthy:
          EXPECT_TRUE(rs.empty());
          break;
      }
    }
    if (type == CataractType::kCortical) {
      EXPECT_GT(spoke_counts[1], 0);
      EXPECT_GT(spoke_counts[2], 0);
      EXPECT_GT(spoke_counts[3], 0);
    }
    if (type == CataractType::kNuclear) {
      // Median opacity area near the 0.8 mm^2 anchor (Lima et al. 2011's five
      // subjects: median 0.82), and their 0.34 .. 1.46 mm^2 inside the
      // central 80% of the draws. 2000 draws: SE of ln(median) ~0.015.
      EXPECT_NEAR(std::log(median_of(nuclear_areas)), std::log(0.8), 0.07);
      std::vector<double> sorted = nuclear_areas;
      std::sort(sorted.begin(), sorted.end());
      EXPECT_LT(sorted[sorted.size() / 10], 0.46);
      EXPECT_GT(sorted[sorted.size() * 9 / 10], 1.46);
    }
  }
}

TEST(Cohort, TypeFrequenciesMatchTheWeights) {
  const CohortSpec spec = mixed_spec(3000);
  const std::vector<CohortMember>& members = big_mixed_cohort();
  std::map<CataractType, int> count;
  for (const CohortMember& m : members) ++count[m.type];
  double total_weight = 0.0;
  for (const auto& [type, w] : spec.type_weights) total_weight += w;
  double chi2 = 0.0;
  for (const auto& [type, w] : spec.type_weights) {
    const double expected = spec.size * w / total_weight;
    const double d = count[type] - expected;
    chi2 += d * d / expected;
  }
  const int df = static_cast<int>(spec.type_weights.size()) - 1;
  const double limit = boost::math::quantile(boost::math::chi_squared_distribution<double>(df), 0.999);
  EXPECT_LT(chi2, limit);

  // A type that is absent, or has weight 0, never occurs.
  CohortSpec some;
  some.size = 300;
  some.type_weights = {{CataractType::kCortical, 1.0}, {CataractType::kScratch, 0.0}};
  for (const CohortMember& m : draw_cohort(some, 3)) EXPECT_EQ(m.type, CataractType::kCortical);
}

// The published C-Quant figures, log10(s) mean and SD: Gholami, Reus & van
// den Berg 2017 (J Ophthalmol 2017:5649532) for nuclear, cortical and
// posterior subcapsular; mixed as the mean of nuclear and cortical; scratch
// and uniform the generator's stated anchors (1.22 and 1.09, SD 0.15);
// healthy: van den Berg et al. 2007's age norm 0.87 + log10(1 + (age/65)^4),
// SD 0.10. Tolerance: 4 standard errors of the mean and of the SD.
TEST(Cohort, DrawnStraylightHasThePublishedMeanAndSd) {
  struct Figure {
    CataractType type;
    double mean;
    double sd;
  };
  const std::vector<Figure> figures = {
      {CataractType::kNuclear, 1.22, 0.20},  {CataractType::kCortical, 1.26, 0.23},
      {CataractType::kPosteriorSubcapsular, 1.48, 0.34}, {CataractType::kMixed, 1.24, 0.215},
      {CataractType::kScratch, 1.22, 0.15},  {CataractType::kUniform, 1.09, 0.15},
      {CataractType::kHealthy, 0.0, 0.10},  // residual from the age norm
  };
  for (const Figure& f : figures) {
    SCOPED_TRACE(cataract_type_name(f.type));
    std::vector<double> v;
    for (const CohortMember& m : one_type_cohort(f.type)) {
      double x = m.log_straylight;
      if (f.type == CataractType::kHealthy) x -= 0.87 + std::log10(1.0 + std::pow(m.age_years / 65.0, 4.0));
      v.push_back(x);
    }
    const double n = static_cast<double>(v.size());
    EXPECT_NEAR(mean_of(v), f.mean, 4.0 * f.sd / std::sqrt(n));
    EXPECT_NEAR(sd_of(v), f.sd, 4.0 * f.sd / std::sqrt(2.0 * (n - 1.0)));
  }
  EXPECT_NEAR(healthy_log_straylight(65.0), 0.87 + std::log10(2.0), 1e-12);
  EXPECT_NEAR(healthy_log_straylight(20.0), 0.87 + std::log10(1.0 + std::pow(20.0 / 65.0, 4.0)), 1e-12);
}

TEST(Cohort, OpacitiesAtTypicalStraylightLookLikeTheExampleEyes) {
  // Medians over 2000 members against the example eyes' ranges
  // (t0 0.2 .. 0.6, s0 0.25 .. 0.65).
  struct Range {
    CataractType type;
    double t_lo, t_hi, s_lo, s_hi;
  };
  const std::vector<Range> ranges = {
      {CataractType::kNuclear, 0.35, 0.55, 0.30, 0.50},  // e2: 0.45, 0.4
      {CataractType::kCortical, 0.30, 0.50, 0.35, 0.55},  // e3: 0.3 .. 0.35, 0.45 .. 0.5
      {CataractType::kPosteriorSubcapsular, 0.10, 0.30, 0.55, 0.75},  // e4: 0.2, 0.65
      {CataractType::kScratch, 0.35, 0.55, 0.30, 0.50},  // e5: 0.45, 0.4
      {CataractType::kUniform, 0.50, 0.70, 0.15, 0.35},  // e6: 0.6, 0.25
  };
  for (const Range& r : ranges) {
    SCOPED_TRACE(cataract_type_name(r.type));
    std::vector<double> t, s;
    std::vector<std::pair<double, double>> logs_t;
    for (const CohortMember& m : one_type_cohort(r.type)) {
      for (const Region& reg : m.eye.regions) {
        t.push_back(reg.transmission);
        s.push_back(reg.scatter);
      }
      logs_t.emplace_back(m.log_straylight, m.eye.regions.front().transmission);
    }
    EXPECT_GE(median_of(t), r.t_lo);
    EXPECT_LE(median_of(t), r.t_hi);
    EXPECT_GE(median_of(s), r.s_lo);
    EXPECT_LE(median_of(s), r.s_hi);
    // The mapping is monotone: more straylight, less direct light.
    std::sort(logs_t.begin(), logs_t.end());
    for (std::size_t k = 1; k < logs_t.size(); ++k) EXPECT_LE(logs_t[k].second, logs_t[k - 1].second);
  }
}

TEST(Cohort, AgesAreUniformOverTheRange) {
  const std::vector<CohortMember>& members = big_mixed_cohort();
  const double lo = 50.0, hi = 85.0;  // CohortSpec's defaults
  std::vector<double> ages;
  std::vector<int> bins(10, 0);
  for (const CohortMember& m : members) {
    ASSERT_GE(m.age_years, lo);
    ASSERT_LE(m.age_years, hi);
    ages.push_back(m.age_years);
    ++bins[std::min(9, static_cast<int>((m.age_years - lo) / (hi - lo) * 10.0))];
  }
  const double n = static_cast<double>(ages.size());
  EXPECT_NEAR(mean_of(ages), 0.5 * (lo + hi), 4.0 * (hi - lo) / std::sqrt(12.0 * n));
  EXPECT_NEAR(sd_of(ages), (hi - lo) / std::sqrt(12.0), 0.35);
  EXPECT_LT(*std::min_element(ages.begin(), ages.end()), lo + 0.5);
  EXPECT_GT(*std::max_element(ages.begin(), ages.end()), hi - 0.5);
  double chi2 = 0.0;
  for (int b : bins) chi2 += (b - n / 10.0) * (b - n / 10.0) / (n / 10.0);
  EXPECT_LT(chi2, boost::math::quantile(boost::math::chi_squared_distribution<double>(9), 0.999));

  CohortSpec fixed = one_type_spec(CataractType::kHealthy, 20);
  fixed.age_min_years = fixed.age_max_years = 70.0;
  for (const CohortMember& m : draw_cohort(fixed, 5)) EXPECT_EQ(m.age_years, 70.0);
}

TEST(Cohort, PupilDiameterMatchesTheUnifiedFormulaByHand) {
  // Worked outside catra from Watson & Yellott 2012: F = L a M(e),
  // D_SD = 7.75 - 5.75 (F/846)^0.41 / ((F/846)^0.41 + 2),
  // D = D_SD + (y - 28.58)(0.02132 - 0.009562 D_SD).
  // L 100, a 100: F/846 = 11.8203, ^0.41 = 2.75277, D_SD = 4.41962;
  // at 65: + 36.42 (0.02132 - 0.042261) = -0.76268 -> 3.65697.
  EXPECT_NEAR(pupil_diameter_mm(100.0, 100.0, 65.0), 3.6569671769, 1e-8);
  EXPECT_NEAR(pupil_diameter_mm(100.0, 100.0, 28.58), 4.4196150586, 1e-8);
  EXPECT_NEAR(pupil_diameter_mm(10.0, 100.0, 40.0), 5.3609023704, 1e-8);
  EXPECT_NEAR(pupil_diameter_mm(1.0, 400.0, 70.0), 4.6298580599, 1e-8);
  // One eye adapted: M(1) = 0.1, so F = 1000 (the binocular 10 cd/m^2 case).
  EXPECT_NEAR(pupil_diameter_mm(100.0, 100.0, 65.0, 1), 4.5206216511, 1e-8);
}

TEST(Cohort, PupilShrinksWithLuminanceAndAge) {
  for (double age : {30.0, 50.0, 70.0, 85.0}) {
    double prev = 1e9;
    for (double log_l = -2.0; log_l <= 4.0; log_l += 0.25) {
      const double d = pupil_diameter_mm(std::pow(10.0, log_l), 100.0, age);
      EXPECT_LT(d, prev) << "age " << age << " log L " << log_l;
      prev = d;
    }
  }
  for (double lum : {1.0, 10.0, 100.0, 1000.0}) {
    double prev = 1e9;
    for (double age = 20.0; age <= 90.0; age += 5.0) {
      const double d = pupil_diameter_mm(lum, 100.0, age);
      EXPECT_LT(d, prev) << "L " << lum << " age " << age;
      prev = d;
    }
  }
  EXPECT_GT(pupil_diameter_mm(100.0, 100.0, 60.0, 1), pupil_diameter_mm(100.0, 100.0, 60.0, 2));
}

TEST(Cohort, MemberPupilIsTheFormulasRadius) {
  CohortSpec spec = mixed_spec(100);
  spec.observer_spread = 0.0;  // no person-to-person spread of the pupil either
  spec.luminance_cd_m2 = 30.0;
  spec.field_area_deg2 = 200.0;
  for (const CohortMember& m : draw_cohort(spec, 17)) {
    const double r = std::clamp(0.5 * pupil_diameter_mm(30.0, 200.0, m.age_years), 0.5, 4.5);
    EXPECT_NEAR(m.eye.pupil_radius_mm, r, 5e-4 + 1e-12);
  }
  // With the spread, radii scatter around the formula (SD 0.15 mm of radius).
  spec.observer_spread = 1.0;
  spec.size = 1000;
  std::vector<double> dev;
  for (const CohortMember& m : draw_cohort(spec, 17)) {
    dev.push_back(m.eye.pupil_radius_mm - 0.5 * pupil_diameter_mm(30.0, 200.0, m.age_years));
    EXPECT_GE(m.eye.pupil_radius_mm, 0.5);
    EXPECT_LE(m.eye.pupil_radius_mm, 4.5);
  }
  EXPECT_NEAR(mean_of(dev), 0.0, 4.0 * 0.15 / std::sqrt(1000.0));
  EXPECT_NEAR(sd_of(dev), 0.15, 4.0 * 0.15 / std::sqrt(2.0 * 999.0));
}

TEST(Cohort, ZeroSpreadGivesExactlyTheStandardObserver) {
  CohortSpec spec = mixed_spec(200);
  spec.observer_spread = 0.0;
  const ObserverParams def;
  for (const CohortMember& m : draw_cohort(spec, 23)) {
    EXPECT_EQ(m.eye_toml.find("[observer]"), std::string::npos) << m.eye_toml;
    expect_same_eye(m.eye, [&] {
      Eye e = m.eye;
      e.observer = def;
      return e;
    }(), m.id);
  }
}

TEST(Cohort, ObserversSpreadAroundTheDefaultsWithinTheValidRanges) {
  const std::vector<CohortMember>& members = big_mixed_cohort();
  std::vector<double> lapse, weber, fading, rho, young_c, old_c, young_rt, old_rt;
  int differs = 0;
  for (const CohortMember& m : members) {
    const ObserverParams& o = m.eye.observer;
    // The eye file's rules (eye-model.md 6), all already enforced by the parse.
    EXPECT_GE(o.lapse_rate, 0.0);
    EXPECT_LE(o.lapse_rate, 0.5);
    EXPECT_GT(o.fading_threshold, 0.0);
    EXPECT_LT(o.fading_threshold, 1.0);
    EXPECT_GT(o.contrast_threshold, 0.0);
    EXPECT_LE(o.contrast_threshold, 1.0);
    EXPECT_GE(o.stiles_crawford_rho, 0.0);
    EXPECT_GT(o.response_time_s, 0.0);
    EXPECT_EQ(o.fatigue_per_min, 0.0);
    EXPECT_EQ(o.drift_mm_per_sqrt_min, 0.0);
    differs += m.eye_toml.find("[observer]") != std::string::npos;
    lapse.push_back(o.lapse_rate);
    weber.push_back(o.weber_fraction);
    fading.push_back(o.fading_threshold);
    rho.push_back(o.stiles_crawford_rho);
    if (m.age_years < 60.0) {
      young_c.push_back(std::log10(o.contrast_threshold));
      young_rt.push_back(std::log(o.response_time_s));
    } else if (m.age_years > 75.0) {
      old_c.push_back(std::log10(o.contrast_threshold));
      old_rt.push_back(std::log(o.response_time_s));
    }
  }
  EXPECT_EQ(differs, static_cast<int>(members.size()));
  const double n = static_cast<double>(members.size());
  // Means at the defaults (4 SE), with the stated spreads.
  EXPECT_NEAR(mean_of(lapse), 0.02, 4.0 * 0.014 / std::sqrt(n));   // Beta(2, 98): SD 0.0139
  EXPECT_NEAR(sd_of(lapse), 0.0139, 0.002);
  EXPECT_NEAR(mean_of(weber), 0.08, 4.0 * 0.024 / std::sqrt(n));   // log-normal, CV 0.3
  EXPECT_NEAR(sd_of(weber) / mean_of(weber), 0.3, 0.03);
  EXPECT_NEAR(mean_of(fading), 0.3, 4.0 * 0.05 / std::sqrt(n));    // N(0.3, 0.05)
  EXPECT_NEAR(mean_of(rho), 0.05, 4.0 * 0.01 / std::sqrt(n));      // Applegate & Lakshminarayanan 1993
  EXPECT_NEAR(sd_of(rho), 0.01, 0.001);
  // Contrast thresholds and response times rise with age: the groups' mean
  // ages differ by about 25 years, 0.006 log10 and 0.008 ln per year.
  EXPECT_NEAR(mean_of(old_c) - mean_of(young_c), 0.006 * 25.0, 0.05);
  EXPECT_GT(mean_of(old_rt), mean_of(young_rt));
}

TEST(Cohort, DensityScaleRaisesAttenuation) {
  CohortSpec base = mixed_spec(300);
  CohortSpec denser = base;
  denser.density_scale = 1.6;
  CohortSpec lighter = base;
  lighter.density_scale = 0.5;
  const std::vector<CohortMember> a = draw_cohort(base, 41);
  const std::vector<CohortMember> b = draw_cohort(denser, 41);
  const std::vector<CohortMember> c = draw_cohort(lighter, 41);
  int raised = 0, with_regions = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    SCOPED_TRACE(a[k].eye_toml + "\n" + b[k].eye_toml);
    ASSERT_EQ(a[k].type, b[k].type);
    ASSERT_EQ(a[k].eye.regions.size(), b[k].eye.regions.size());
    EXPECT_EQ(a[k].eye.pupil_radius_mm, b[k].eye.pupil_radius_mm);
    if (a[k].eye.regions.empty()) continue;
    ++with_regions;
    for (std::size_t j = 0; j < a[k].eye.regions.size(); ++j) {
      const Region& ra = a[k].eye.regions[j];
      const Region& rb = b[k].eye.regions[j];
      const Region& rc = c[k].eye.regions[j];
      EXPECT_EQ(ra.points_mm, rb.points_mm);  // the same shape, only denser
      EXPECT_EQ(ra.radii_mm, rb.radii_mm);
      EXPECT_LE(rb.transmission, ra.transmission);
      EXPECT_GE(rb.scatter, ra.scatter);
      EXPECT_GE(rc.transmission, ra.transmission);
      EXPECT_LE(rc.scatter, ra.scatter);
      EXPECT_GE(rb.transmission, 0.0);
      EXPECT_LE(rb.transmission + rb.scatter, 1.0 + 1e-12);
    }
    // Attenuation (eye-model.md 5) at a point inside the first region.
    const Region& r0 = a[k].eye.regions.front();
    const glm::dvec2 p = r0.shape == Shape::kPolyline ? r0.points_mm[1] : r0.center_mm;
    auto atten = [&](const Eye& eye) {
      const LensPoint lp = lens_at(eye, p);
      return 1.0 - (lp.t + lp.s * kappa(lp.sigma_deg));
    };
    const double aa = atten(a[k].eye), ab = atten(b[k].eye), ac = atten(c[k].eye);
    EXPECT_GE(ab, aa - 1e-12);
    EXPECT_LE(ac, aa + 1e-12);
    raised += ab > aa + 1e-6 && ac < aa - 1e-6;
  }
  EXPECT_EQ(raised, with_regions);
}

// ---------------------------------------------------------------------------
// parse_cohort.

constexpr const char* kStudyFile = "studies/under-test.toml";

// The [cohort] table of a study file with the given body, parsed.
Result<CohortSpec> parse_body(const std::string& body) {
  auto parsed = parse_toml_text("[cohort]\n" + body, kStudyFile);
  if (!parsed.ok()) return parsed.error();
  ConfigTable top(parsed.value(), kStudyFile, "");
  auto cohort = top.table("cohort");
  if (!cohort.ok()) return cohort.error();
  return parse_cohort(*cohort.value());
}

::testing::AssertionResult rejects(const std::string& body, const std::string& key, const std::string& rule) {
  const Result<CohortSpec> r = parse_body(body);
  if (r.ok()) return ::testing::AssertionFailure() << "accepted; expected a rejection of `" << key << "`";
  const std::string& m = r.error().message;
  if (m.find(kStudyFile) == std::string::npos) return ::testing::AssertionFailure() << "no file named: " << m;
  if (m.find("`" + key + "`") == std::string::npos) return ::testing::AssertionFailure() << "no `" << key << "`: " << m;
  if (m.find(rule) == std::string::npos) return ::testing::AssertionFailure() << "no rule \"" << rule << "\": " << m;
  return ::testing::AssertionSuccess();
}

TEST(Cohort, ParseReadsEveryKey) {
  auto r = parse_body(
      "size = 12\n"
      "types = { nuclear = 0.3, cortical = 0.2, posterior_subcapsular = 0.1, mixed = 0.1, scratch = 0.05, "
      "uniform = 0.05, healthy = 0.2 }\n"
      "age_years = [55, 80]\n"
      "luminance_cd_m2 = 50\n"
      "field_area_deg2 = 150.5\n"
      "observer_spread = 0.5\n"
      "density_scale = 1.25\n"
      "observer_model = \"logistic\"\n"
      "late_press_share = 0.2\n"
      "first_brighter_bias = 0.05\n");
  ASSERT_TRUE(r.ok()) << r.error().message;
  const CohortSpec& s = r.value();
  EXPECT_EQ(s.size, 12);
  EXPECT_EQ(s.type_weights.size(), 7u);
  EXPECT_EQ(s.type_weights.at(CataractType::kPosteriorSubcapsular), 0.1);
  EXPECT_EQ(s.type_weights.at(CataractType::kHealthy), 0.2);
  EXPECT_EQ(s.age_min_years, 55.0);
  EXPECT_EQ(s.age_max_years, 80.0);
  EXPECT_EQ(s.luminance_cd_m2, 50.0);
  EXPECT_EQ(s.field_area_deg2, 150.5);
  EXPECT_EQ(s.observer_spread, 0.5);
  EXPECT_EQ(s.density_scale, 1.25);
  EXPECT_EQ(s.observer_model, PsychometricShape::kLogistic);
  EXPECT_EQ(s.late_press_share, 0.2);
  EXPECT_EQ(s.first_brighter_bias, 0.05);

  // Absent keys keep CohortSpec's defaults; given types replace the default.
  auto d = parse_body("types = { scratch = 1 }\n");
  ASSERT_TRUE(d.ok()) << d.error().message;
  EXPECT_EQ(d.value().size, CohortSpec{}.size);
  EXPECT_EQ(d.value().type_weights.size(), 1u);
  EXPECT_EQ(d.value().type_weights.count(CataractType::kNuclear), 0u);
  EXPECT_EQ(d.value().age_min_years, CohortSpec{}.age_min_years);
  EXPECT_TRUE(parse_body("").ok());
  EXPECT_TRUE(parse_body("age_years = [70, 70]\n").ok());
}

TEST(Cohort, ParseRejectsEachBadKeyByName) {
  EXPECT_TRUE(rejects("size = 0\n", "cohort.size", "must be >= 1"));
  EXPECT_TRUE(rejects("size = 2.5\n", "cohort.size", "integer"));
  EXPECT_TRUE(rejects("sizes = 10\n", "cohort.sizes", "unknown key"));
  EXPECT_TRUE(rejects("types = { nucleer = 1 }\n", "cohort.types.nucleer", "known: nuclear, cortical"));
  EXPECT_TRUE(rejects("types = { nuclear = -1 }\n", "cohort.types.nuclear", "must be >= 0"));
  EXPECT_TRUE(rejects("types = { nuclear = 0, healthy = 0 }\n", "cohort.types", "positive sum"));
  EXPECT_TRUE(rejects("types = {}\n", "cohort.types", "positive sum"));
  EXPECT_TRUE(rejects("types = { nuclear = \"lots\" }\n", "cohort.types.nuclear", "number"));
  EXPECT_TRUE(rejects("types = 3\n", "cohort.types", "table"));
  EXPECT_TRUE(rejects("age_years = [0, 60]\n", "cohort.age_years", "0 < min <= max <= 100"));
  EXPECT_TRUE(rejects("age_years = [70, 60]\n", "cohort.age_years", "0 < min <= max <= 100"));
  EXPECT_TRUE(rejects("age_years = [60, 101]\n", "cohort.age_years", "0 < min <= max <= 100"));
  EXPECT_TRUE(rejects("age_years = [60]\n", "cohort.age_years", "two numbers"));
  EXPECT_TRUE(rejects("luminance_cd_m2 = 0\n", "cohort.luminance_cd_m2", "must be > 0"));
  EXPECT_TRUE(rejects("luminance_cd_m2 = nan\n", "cohort.luminance_cd_m2", "must be > 0"));
  EXPECT_TRUE(rejects("field_area_deg2 = -4\n", "cohort.field_area_deg2", "must be > 0"));
  EXPECT_TRUE(rejects("observer_spread = -0.1\n", "cohort.observer_spread", "must be >= 0"));
  EXPECT_TRUE(rejects("density_scale = 0\n", "cohort.density_scale", "must be > 0"));
  EXPECT_TRUE(rejects("density_scale = inf\n", "cohort.density_scale", "must be > 0"));
  EXPECT_TRUE(rejects("observer_model = \"gumbel\"\n", "cohort.observer_model", "known: probit, logistic, weibull"));
  EXPECT_TRUE(rejects("late_press_share = 1.5\n", "cohort.late_press_share", "must be in [0, 1]"));
  EXPECT_TRUE(rejects("first_brighter_bias = 3\n", "cohort.first_brighter_bias", "must be in [-1, 1]"));
}

TEST(Cohort, AnObserverVariantChangesOnlyTheVariantKeys) {
  CohortSpec plain;
  plain.size = 3;
  plain.type_weights = {{CataractType::kCortical, 1.0}};
  CohortSpec variant = plain;
  variant.observer_model = PsychometricShape::kWeibull;
  variant.late_press_share = 0.3;
  variant.first_brighter_bias = 0.05;
  const auto a = draw_cohort(plain, 1004), b = draw_cohort(variant, 1004);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(b[k].eye.observer.model, PsychometricShape::kWeibull);
    EXPECT_EQ(b[k].eye.observer.late_press_share, 0.3);
    EXPECT_EQ(b[k].eye.observer.first_brighter_bias, 0.05);
    // Same eye and same drawn parameters otherwise.
    EXPECT_EQ(a[k].eye.regions.size(), b[k].eye.regions.size());
    EXPECT_EQ(a[k].eye.pupil_radius_mm, b[k].eye.pupil_radius_mm);
    EXPECT_EQ(a[k].eye.observer.fading_threshold, b[k].eye.observer.fading_threshold);
    EXPECT_EQ(a[k].eye.observer.lapse_rate, b[k].eye.observer.lapse_rate);
    EXPECT_NE(b[k].eye_toml.find("model = \"weibull\""), std::string::npos);
  }
}

}  // namespace
}  // namespace catra
