// Cohorts of simulated people (cohort.h). Every number a member gets is drawn
// from a distribution whose centre and spread are cited beside it: a published
// figure where the literature has one, otherwise a stated anchor (mostly the
// example eyes of shared/eyes, which the project took as typical).
//
// Each member has its own stream, Rng(seed, index, kCohort), and draws in a
// fixed order: type, age, log(s), pupil, the observer block (always the same
// number of draws), then the shape of its opacities. So member k depends only
// on (seed, k) and the spec, and two specs that differ only in density_scale
// or luminance give the same people with the same opacities.
#include "studies/cohort.h"

#include "observers/eye_toml.h"

#include <algorithm>
#include <filesystem>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include <boost/math/distributions/beta.hpp>
#include <glm/vec2.hpp>

#include "engine/core/rng.h"

namespace catra {

namespace {

struct TypeName {
  CataractType type;
  const char* name;
};
constexpr std::array<TypeName, 7> kTypeNames = {{
    {CataractType::kNuclear, "nuclear"},
    {CataractType::kCortical, "cortical"},
    {CataractType::kPosteriorSubcapsular, "posterior_subcapsular"},
    {CataractType::kMixed, "mixed"},
    {CataractType::kScratch, "scratch"},
    {CataractType::kUniform, "uniform"},
    {CataractType::kHealthy, "healthy"},
}};

std::string known_type_names() {
  std::string out;
  for (const TypeName& t : kTypeNames) out += (out.empty() ? "" : ", ") + std::string(t.name);
  return out;
}

// ---------------------------------------------------------------------------
// Straylight. log10(s) of the C-Quant (psychophysical compensation
// comparison), the one whole-eye measure of forward scatter with large
// published samples by cataract type.

// The C-Quant literature (van den Berg et al.; Cerviño et al. 2008) as pooled
// from five studies by Gholami, Reus & van den Berg 2017 (J Ophthalmol
// 2017:5649532): nuclear 1.22 +- 0.20 (592 eyes), cortical 1.26 +- 0.23
// (776 eyes), posterior subcapsular 1.48 +- 0.34 (75 eyes), mean +- SD.
constexpr double kNuclearLogS = 1.22, kNuclearLogSSd = 0.20;
constexpr double kCorticalLogS = 1.26, kCorticalLogSSd = 0.23;
constexpr double kPscLogS = 1.48, kPscLogSSd = 0.34;
// Mixed (nuclear with a cortical spoke): the mean of the nuclear and cortical
// figures above, both for the mean and the SD (no pooled figure is published).
constexpr double kMixedLogS = 0.5 * (kNuclearLogS + kCorticalLogS);
constexpr double kMixedLogSSd = 0.5 * (kNuclearLogSSd + kCorticalLogSSd);
// Scratch and uniform have no C-Quant figure of their own. Stated anchors: at
// the mean, the mapping below gives the example eyes e5 (the paper's 0.5 mm
// contact-lens scratch: t0 0.45) and e6 (t0 0.6); SD 0.15, between the
// healthy population's 0.10 and the nuclear group's 0.20.
constexpr double kScratchLogS = 1.22, kScratchLogSSd = 0.15;
constexpr double kUniformLogS = 1.09, kUniformLogSSd = 0.15;
// Healthy: van den Berg et al. 2007 (Am J Ophthalmol 144:358), 2,422 drivers:
// log(s) = constant + log10(1 + (age/65)^4), doubling by 65, population SD
// about 0.10 around the norm. The constant, 0.87, is the young normal value of
// van den Berg's "Introduction to straylight" (log(s) about 0.87).
constexpr double kClearLensLogS = 0.87;
constexpr double kHealthyLogSSd = 0.10;

struct Normal {
  double mean;
  double sd;
};
Normal log_straylight_distribution(CataractType type, double age_years) {
  switch (type) {
    case CataractType::kNuclear: return {kNuclearLogS, kNuclearLogSSd};
    case CataractType::kCortical: return {kCorticalLogS, kCorticalLogSSd};
    case CataractType::kPosteriorSubcapsular: return {kPscLogS, kPscLogSSd};
    case CataractType::kMixed: return {kMixedLogS, kMixedLogSSd};
    case CataractType::kScratch: return {kScratchLogS, kScratchLogSSd};
    case CataractType::kUniform: return {kUniformLogS, kUniformLogSSd};
    case CataractType::kHealthy: return {healthy_log_straylight(age_years), kHealthyLogSSd};
  }
  CATRA_CHECK(false, "unhandled cataract type");
}

// From log(s) to the eye model. The eye model's healthy eye (e1) has a clear
// lens at every age, so the opacity must carry all of the straylight a member
// has beyond a clear lens: the excess is taken over the clear-lens baseline
// kClearLensLogS, not over the age norm. (At the ages of cataract patients the
// published cataract means lie close to the age norm, 1.24 at 70 (van den Berg
// 2007 found the cataract eyes' increase "relatively mild"), so an excess over
// the same-age norm would leave most nuclear eyes without an opacity.)
//
// With s the member's straylight and s_clear that of a clear lens, the
// relative excess is r = s / s_clear - 1, and the opacity takes the share
//
//   q = 1 - t0 = r / (1 + r) = 1 - s_clear / s,   clamped to [0.05, 0.9],
//
// from the direct beam (its odds q / (1 - q) are the relative excess r), of
// which s0 = share * q is scattered forward and (1 - share) * q absorbed.
// Monotone in log(s), with no free constant: the nuclear mean (1.22) gives
// t0 = 10^-(1.22 - 0.87) = 0.45, e2's; the cortical mean gives t0 0.41 (e3:
// 0.3 .. 0.35) and the PSC mean 0.25 (e4: 0.2); +-1 SD of nuclear spans t0
// 0.71 .. 0.28. The floor keeps a drawn cataract (faintly) present; the cap keeps
// some direct light (t0 >= 0.1) before density_scale.
constexpr double kMinRemoved = 0.05;
constexpr double kMaxRemoved = 0.9;
double removed_share(double log_s) {
  return std::clamp(1.0 - std::pow(10.0, kClearLensLogS - log_s), kMinRemoved, kMaxRemoved);
}
// Share of the removed light that is scattered forward rather than absorbed,
// s0 / (1 - t0) of the example eyes: e2 0.4/0.55, e3 0.5/0.7, e4 0.65/0.8,
// e5 0.4/0.55, e6 0.25/0.4.
constexpr double kNuclearScatterShare = 0.73;
constexpr double kCorticalScatterShare = 0.70;
constexpr double kPscScatterShare = 0.81;
constexpr double kScratchScatterShare = 0.73;
constexpr double kUniformScatterShare = 0.63;

// ---------------------------------------------------------------------------
// Pupil: the unified formula of Watson & Yellott 2012 (J Vision 12(10):12):
// the Stanley & Davies 1995 formula of the effective corneal flux density
// F = L a M(e), plus Watson & Yellott's age term.
constexpr double kStanleyDaviesFlux = 846.0;  // cd m^-2 deg^2
constexpr double kStanleyDaviesExponent = 0.41;
constexpr double kAgeReferenceYears = 28.58;  // Watson & Yellott's reference age y0
constexpr double kAgeSlope = 0.02132, kAgeSlopePerMm = 0.009562;
// Person-to-person spread of the pupil around the formula: a stated anchor,
// SD 0.3 mm of diameter (the formula already carries the age trend).
constexpr double kPupilDiameterSdMm = 0.3;

// ---------------------------------------------------------------------------
// The observer. Reference age of the age terms: 65, so a 65-year-old's median
// is the standard observer's default.
constexpr double kObserverReferenceAge = 65.0;
// Contrast threshold: Owsley, Sekuler & Siemsen 1983 (Vision Res 23:689)
// found contrast sensitivity at intermediate and high spatial frequencies
// falling with age from middle age on; stated as +0.006 log10 per year
// (0.3 log units over 50 years), with 0.10 log10 between people of one age.
constexpr double kContrastLogPerYear = 0.006;
constexpr double kContrastLogSd = 0.10;
// Response time: the general slowing with age of Salthouse 1996 (Psychol Rev
// 103:403), stated as choice responses 1.5 times slower at 70 than at 20,
// ln(1.5)/50 = 0.008 per year; between people CV 0.25 (stated).
constexpr double kResponseTimeLnPerYear = 0.008;
constexpr double kResponseTimeCv = 0.25;
// Lapses: Beta(2, 98) at spread 1, mean 0.02 and SD 0.014; Wichmann & Hill
// 2001 (Percept Psychophys 63:1293) report lapse rates from 0 to about 0.06.
// The concentration falls as 1/spread^2 so that the SD scales with spread.
constexpr double kLapseConcentration = 100.0;
// Stiles-Crawford rho: Applegate & Lakshminarayanan 1993 (JOSA A 10:1611),
// about 0.05 per mm^2 with SD 0.01 between eyes and no age trend.
constexpr double kRhoSd = 0.01;
// The rest are stated spreads around the defaults of eye-model.md 6.
constexpr double kWeberCv = 0.3;             // brightness-comparison SD between people
constexpr double kFadingThresholdSd = 0.05;  // criterion for "faded"
constexpr double kJudgementCv = 0.3;         // pupil_judgment_sd, fading_sd, psf_*_sd
constexpr double kContrastSlopeSd = 0.5;     // Weibull slope, typically 3 .. 4
constexpr double kFoveaRadiusSdDeg = 0.2;    // about 8% of 2.5 deg
constexpr double kRealignCv = 0.2;
constexpr double kResponseTimeCvCv = 0.2;

// ---------------------------------------------------------------------------
// Drawing helpers. Each takes its normal or uniform variate, so the caller
// fixes the order and count of draws.

double uniform_in(Rng& rng, double lo, double hi) { return lo + (hi - lo) * rng.uniform(); }

// Log-normal with the given mean and coefficient of variation, from z.
double lognormal(double mean, double cv, double z) {
  const double s2 = std::log1p(cv * cv);
  return std::exp(std::log(mean) - 0.5 * s2 + std::sqrt(s2) * z);
}

ObserverParams draw_observer(Rng& rng, double age_years, double spread) {
  // One uniform and 13 normals, always, in this order.
  const double u_lapse = rng.uniform();
  std::array<double, 13> z{};
  for (double& v : z) v = rng.normal();
  ObserverParams o;  // the defaults of eye-model.md 6
  if (spread == 0.0) return o;
  const double k = spread;
  const double dage = age_years - kObserverReferenceAge;

  const double nu = kLapseConcentration / (k * k);
  const boost::math::beta_distribution<double> lapse(o.lapse_rate * nu, (1.0 - o.lapse_rate) * nu);
  o.lapse_rate = std::clamp(boost::math::quantile(lapse, u_lapse), 0.0, 0.5);
  o.pupil_judgment_sd_mm = std::clamp(lognormal(o.pupil_judgment_sd_mm, k * kJudgementCv, z[0]), 0.02, 0.5);
  o.fading_threshold = std::clamp(o.fading_threshold + k * kFadingThresholdSd * z[1], 0.1, 0.6);
  o.fading_sd = std::clamp(lognormal(o.fading_sd, k * kJudgementCv, z[2]), 0.02, 0.3);
  o.weber_fraction = std::clamp(lognormal(o.weber_fraction, k * kWeberCv, z[3]), 0.02, 0.4);
  o.contrast_threshold = std::clamp(
      o.contrast_threshold * std::pow(10.0, k * (kContrastLogPerYear * dage + kContrastLogSd * z[4])), 0.01, 0.5);
  o.contrast_slope = std::clamp(o.contrast_slope + k * kContrastSlopeSd * z[5], 1.5, 6.0);
  o.psf_strength_sd = std::clamp(lognormal(o.psf_strength_sd, k * kJudgementCv, z[6]), 0.01, 0.2);
  o.psf_width_sd = std::clamp(lognormal(o.psf_width_sd, k * kJudgementCv, z[7]), 0.03, 0.6);
  o.fovea_radius_deg = std::clamp(o.fovea_radius_deg + k * kFoveaRadiusSdDeg * z[8], 1.8, 3.2);
  o.stiles_crawford_rho = std::clamp(o.stiles_crawford_rho + k * kRhoSd * z[9], 0.0, 0.15);
  o.realign_threshold_mm = std::clamp(lognormal(o.realign_threshold_mm, k * kRealignCv, z[10]), 0.1, 1.0);
  o.response_time_s = std::clamp(
      lognormal(o.response_time_s * std::exp(k * kResponseTimeLnPerYear * dage), k * kResponseTimeCv, z[11]), 0.3,
      6.0);
  o.response_time_cv = std::clamp(lognormal(o.response_time_cv, k * kResponseTimeCvCv, z[12]), 0.05, 1.0);
  // fatigue_per_min and drift_mm_per_sqrt_min stay 0: the failure sweeps set them.
  return o;
}

// ---------------------------------------------------------------------------
// Opacities before they are written.
struct Draft {
  const char* shape = "uniform";  // ellipse | polyline | uniform
  glm::dvec2 center_mm{0.0, 0.0};
  glm::dvec2 radii_mm{0.0, 0.0};
  double angle_deg = 0.0;
  std::vector<glm::dvec2> points_mm;
  double width_mm = 0.0;
  double edge_mm = 0.05;
  double scatter_share = 0.0;  // s0 / (1 - t0)
  double sigma_deg = 0.0;
};

glm::dvec2 polar(double r, double deg) {
  const double a = deg * std::numbers::pi / 180.0;
  return {r * std::cos(a), r * std::sin(a)};
}

// A filled ellipse of the given area (mm^2), aspect (minor/major) and centre.
Draft ellipse(glm::dvec2 center, double area_mm2, double aspect, double angle_deg) {
  Draft d;
  d.shape = "ellipse";
  d.center_mm = center;
  const double major = std::sqrt(area_mm2 / (std::numbers::pi * aspect));
  d.radii_mm = {major, major * aspect};
  d.angle_deg = angle_deg;
  return d;
}

// Nuclear: one central ellipse. Centre N(0, 0.2) mm per axis (stated). Area
// log-normal with median 0.8 mm^2 and sigma 0.55 in ln: the five subjects of
// Lima et al. (SIGGRAPH 2011: 1.46, 0.86, 0.82, 0.46, 0.34 mm^2) have median
// 0.82 and ln-SD 0.57; the 95% range 0.27 .. 2.4 mm^2 spans early to
// moderate LOCS III nuclear grades. Aspect U(0.75, 1) like e2 (0.875).
// Soft edge U(0.1, 0.3) mm; halo sigma U(1.2, 2.0) deg (e2: 1.5).
Draft draw_nuclear(Rng& rng) {
  const glm::dvec2 c{std::clamp(0.2 * rng.normal(), -0.8, 0.8), std::clamp(0.2 * rng.normal(), -0.8, 0.8)};
  const double area = std::clamp(0.8 * std::exp(0.55 * rng.normal()), 0.15, 3.0);
  const double aspect = uniform_in(rng, 0.75, 1.0);
  Draft d = ellipse(c, area, aspect, uniform_in(rng, 0.0, 180.0));
  d.edge_mm = uniform_in(rng, 0.1, 0.3);
  d.scatter_share = kNuclearScatterShare;
  d.sigma_deg = uniform_in(rng, 1.2, 2.0);
  return d;
}

// Cortical spoke: a polyline from the lens periphery (2.2 .. 2.8 mm, at or
// beyond the pupil edge) inward to 0.6 .. 1.4 mm, gently bent (3 deg per
// segment), width U(0.2, 0.4) mm, like e3's spokes.
Draft draw_spoke(Rng& rng, double angle_deg, double sigma_deg) {
  const double r_out = uniform_in(rng, 2.2, 2.8);
  const double r_in = uniform_in(rng, 0.6, 1.4);
  const double bend1 = 3.0 * rng.normal();
  const double bend2 = bend1 + 3.0 * rng.normal();
  Draft d;
  d.shape = "polyline";
  d.points_mm = {polar(r_out, angle_deg), polar(0.5 * (r_out + r_in), angle_deg + bend1), polar(r_in, angle_deg + bend2)};
  d.width_mm = uniform_in(rng, 0.2, 0.4);
  d.edge_mm = 0.05;
  d.scatter_share = kCorticalScatterShare;
  d.sigma_deg = sigma_deg;
  return d;
}

// Cortical: 1 .. 3 spokes spread around the lens; one halo sigma U(1.5, 2.5)
// deg for all (e3: 2.0).
std::vector<Draft> draw_cortical(Rng& rng) {
  const int n = 1 + rng.uniform_int(3);
  const double first = uniform_in(rng, 0.0, 360.0);
  const double sigma = uniform_in(rng, 1.5, 2.5);
  std::vector<Draft> out;
  for (int j = 0; j < n; ++j) {
    const double jitter = j == 0 ? 0.0 : 20.0 * rng.normal();
    out.push_back(draw_spoke(rng, first + j * 360.0 / n + jitter, sigma));
  }
  return out;
}

// Posterior subcapsular: a small dense central ellipse like e4. Area
// U(0.3, 1.0) mm^2 (e4: 0.71), centre N(0, 0.15) mm, aspect U(0.8, 1), edge
// U(0.05, 0.15) mm, halo sigma U(0.8, 1.2) deg (e4: 0.9).
Draft draw_psc(Rng& rng) {
  const glm::dvec2 c{std::clamp(0.15 * rng.normal(), -0.6, 0.6), std::clamp(0.15 * rng.normal(), -0.6, 0.6)};
  const double area = uniform_in(rng, 0.3, 1.0);
  const double aspect = uniform_in(rng, 0.8, 1.0);
  Draft d = ellipse(c, area, aspect, uniform_in(rng, 0.0, 180.0));
  d.edge_mm = uniform_in(rng, 0.05, 0.15);
  d.scatter_share = kPscScatterShare;
  d.sigma_deg = uniform_in(rng, 0.8, 1.2);
  return d;
}

// Scratch: the paper's contact-lens scratch, like e5: a zigzag of four points
// over U(2, 3) mm through a point N(0, 0.3) mm from the centre, each point
// U(0.4, 0.6) mm to alternate sides; width U(0.45, 0.55) mm (the paper's
// 0.5 mm), a hard-ish 0.02 mm edge, halo sigma U(1.2, 1.8) deg (e5: 1.5).
Draft draw_scratch(Rng& rng) {
  const glm::dvec2 c{0.3 * rng.normal(), 0.3 * rng.normal()};
  const double dir = uniform_in(rng, 0.0, 180.0);
  const double length = uniform_in(rng, 2.0, 3.0);
  const glm::dvec2 along = polar(1.0, dir), across = polar(1.0, dir + 90.0);
  Draft d;
  d.shape = "polyline";
  for (int j = 0; j < 4; ++j) {
    const double s = length * (j / 3.0 - 0.5);
    const double h = (j % 2 == 0 ? 1.0 : -1.0) * uniform_in(rng, 0.4, 0.6);
    d.points_mm.push_back(c + s * along + h * across);
  }
  d.width_mm = uniform_in(rng, 0.45, 0.55);
  d.edge_mm = 0.02;
  d.scatter_share = kScratchScatterShare;
  d.sigma_deg = uniform_in(rng, 1.2, 1.8);
  return d;
}

// Uniform: the whole lens, like e6; halo sigma U(1.5, 2.5) deg (e6: 2.0).
Draft draw_uniform(Rng& rng) {
  Draft d;
  d.shape = "uniform";
  d.scatter_share = kUniformScatterShare;
  d.sigma_deg = uniform_in(rng, 1.5, 2.5);
  return d;
}

std::vector<Draft> draw_opacities(Rng& rng, CataractType type) {
  switch (type) {
    case CataractType::kNuclear: return {draw_nuclear(rng)};
    case CataractType::kCortical: return draw_cortical(rng);
    case CataractType::kPosteriorSubcapsular: return {draw_psc(rng)};
    case CataractType::kMixed: {
      std::vector<Draft> out{draw_nuclear(rng)};
      const double angle = uniform_in(rng, 0.0, 360.0);
      out.push_back(draw_spoke(rng, angle, uniform_in(rng, 1.5, 2.5)));
      return out;
    }
    case CataractType::kScratch: return {draw_scratch(rng)};
    case CataractType::kUniform: return {draw_uniform(rng)};
    case CataractType::kHealthy: return {};
  }
  CATRA_CHECK(false, "unhandled cataract type");
}

// ---------------------------------------------------------------------------
// Writing the eye file.

// x rounded to `decimals` places, without trailing zeros but with one digit
// after the point ("2.0", "0.45", "-1.25"), never "-0.0".
std::string fmt(double x, int decimals) {
  const double scale = std::pow(10.0, decimals);
  double r = std::round(x * scale) / scale;
  if (r == 0.0) r = 0.0;
  std::array<char, 64> buf{};
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), r, std::chars_format::fixed, decimals);
  CATRA_CHECK(res.ec == std::errc{}, "number does not fit");
  std::string s(buf.data(), res.ptr);
  if (s.find('.') == std::string::npos) return s + ".0";
  while (s.back() == '0') s.pop_back();
  if (s.back() == '.') s.push_back('0');
  return s;
}

std::string fmt_pair(glm::dvec2 p, int decimals) { return "[" + fmt(p.x, decimals) + ", " + fmt(p.y, decimals) + "]"; }

// t0 and s0 in units of 1e-4, so that their written sum never exceeds 1.
struct Strength {
  long t = 10000;
  long s = 0;
};
Strength strength(double removed, double scatter_share, double density_scale) {
  double s0 = density_scale * scatter_share * removed;
  double a0 = density_scale * (1.0 - scatter_share) * removed;
  if (s0 + a0 > 1.0) {  // all the light is taken: keep the split, t0 = 0
    const double sum = s0 + a0;
    s0 /= sum;
    a0 /= sum;
  }
  Strength out;
  out.s = std::lround(s0 * 1e4);
  const long a = std::min(std::lround(a0 * 1e4), 10000 - out.s);
  out.t = 10000 - out.s - a;
  return out;
}

std::string fixed4(long units) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%ld.%04ld", units / 10000, units % 10000);
  std::string s(buf);
  while (s.back() == '0' && s[s.size() - 2] != '.') s.pop_back();
  return s;
}

void write_region(std::ostringstream& out, const Draft& d, double removed, double density_scale) {
  out << "\n[[opacity]]\nshape = \"" << d.shape << "\"\n";
  if (std::string(d.shape) == "ellipse") {
    out << "center_mm = " << fmt_pair(d.center_mm, 3) << "\n";
    out << "radii_mm = " << fmt_pair(d.radii_mm, 3) << "\n";
    out << "angle_deg = " << fmt(d.angle_deg, 1) << "\n";
  } else if (std::string(d.shape) == "polyline") {
    out << "points_mm = [";
    for (std::size_t j = 0; j < d.points_mm.size(); ++j) out << (j ? ", " : "") << fmt_pair(d.points_mm[j], 3);
    out << "]\n";
    out << "width_mm = " << fmt(d.width_mm, 3) << "\n";
  }
  if (std::string(d.shape) != "uniform") out << "edge_mm = " << fmt(d.edge_mm, 3) << "\n";
  const Strength st = strength(removed, d.scatter_share, density_scale);
  out << "transmission = " << fixed4(st.t) << "\n";
  out << "scatter = " << fixed4(st.s) << "\n";
  out << "scatter_sigma_deg = " << fmt(d.sigma_deg, 2) << "\n";
}

// Writes the keys whose written value differs from the default.
void write_observer(std::ostringstream& out, const ObserverParams& o) {
  const ObserverParams def;
  std::ostringstream keys;
  auto key = [&](const char* name, double v, double dv) {
    if (fmt(v, 5) != fmt(dv, 5)) keys << name << " = " << fmt(v, 5) << "\n";
  };
  if (o.model != def.model) keys << "model = \"" << psychometric_shape_name(o.model) << "\"\n";
  key("late_press_share", o.late_press_share, def.late_press_share);
  key("first_brighter_bias", o.first_brighter_bias, def.first_brighter_bias);
  key("lapse_rate", o.lapse_rate, def.lapse_rate);
  key("fatigue_per_min", o.fatigue_per_min, def.fatigue_per_min);
  key("pupil_judgment_sd_mm", o.pupil_judgment_sd_mm, def.pupil_judgment_sd_mm);
  key("fading_threshold", o.fading_threshold, def.fading_threshold);
  key("fading_sd", o.fading_sd, def.fading_sd);
  key("weber_fraction", o.weber_fraction, def.weber_fraction);
  key("contrast_threshold", o.contrast_threshold, def.contrast_threshold);
  key("contrast_slope", o.contrast_slope, def.contrast_slope);
  key("psf_strength_sd", o.psf_strength_sd, def.psf_strength_sd);
  key("psf_width_sd", o.psf_width_sd, def.psf_width_sd);
  key("fovea_radius_deg", o.fovea_radius_deg, def.fovea_radius_deg);
  key("stiles_crawford_rho", o.stiles_crawford_rho, def.stiles_crawford_rho);
  key("drift_mm_per_sqrt_min", o.drift_mm_per_sqrt_min, def.drift_mm_per_sqrt_min);
  key("realign_threshold_mm", o.realign_threshold_mm, def.realign_threshold_mm);
  key("response_time_s", o.response_time_s, def.response_time_s);
  key("response_time_cv", o.response_time_cv, def.response_time_cv);
  if (!keys.str().empty()) out << "\n[observer]\n" << keys.str();
}

CataractType draw_type(const std::map<CataractType, double>& weights, double u) {
  double total = 0.0;
  for (const auto& [type, w] : weights) total += w;
  double target = u * total, cumulative = 0.0;
  std::optional<CataractType> last;
  for (const auto& [type, w] : weights) {
    if (w <= 0.0) continue;
    cumulative += w;
    last = type;
    if (target < cumulative) return type;
  }
  CATRA_CHECK(last.has_value(), "cohort type weights have no positive weight");
  return *last;  // rounding at the top end
}

std::string member_id(int index, CataractType type) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "m%03d-", index);
  return buf + std::string(cataract_type_name(type));
}

CohortMember draw_member(const CohortSpec& spec, std::uint64_t seed, int index) {
  Rng rng(seed, static_cast<std::uint64_t>(index), RngComponent::kCohort);
  CohortMember m;
  m.index = index;
  m.type = draw_type(spec.type_weights, rng.uniform());
  m.age_years = spec.age_min_years + (spec.age_max_years - spec.age_min_years) * rng.uniform();
  const Normal ls = log_straylight_distribution(m.type, m.age_years);
  m.log_straylight = ls.mean + ls.sd * rng.normal();
  const double pupil_formula_mm = pupil_diameter_mm(spec.luminance_cd_m2, spec.field_area_deg2, m.age_years, 2);
  const double pupil_mm = pupil_formula_mm + spec.observer_spread * kPupilDiameterSdMm * rng.normal();
  const double pupil_radius_mm = std::clamp(0.5 * pupil_mm, 0.5, 4.5);  // the eye file's range
  ObserverParams observer = draw_observer(rng, m.age_years, spec.observer_spread);
  observer.model = spec.observer_model;
  observer.late_press_share = spec.late_press_share;
  observer.first_brighter_bias = spec.first_brighter_bias;
  const std::vector<Draft> opacities = draw_opacities(rng, m.type);
  m.id = member_id(index, m.type);

  std::ostringstream out;
  const char* what = m.type == CataractType::kHealthy   ? "healthy (no cataract)"
                     : m.type == CataractType::kScratch ? "scratch (a scratched contact lens)"
                                                        : nullptr;
  out << "# Cohort member " << m.id << ": "
      << (what ? std::string(what) : std::string(cataract_type_name(m.type)) + " cataract") << ", age "
      << fmt(m.age_years, 1) << " years, drawn log(s) = " << fmt(m.log_straylight, 4) << "\n";
  out << "# (C-Quant straylight; the opacity carries its excess over a clear lens, density x "
      << fmt(spec.density_scale, 4) << ").\n";
  out << "# Pupil: Watson & Yellott 2012 at " << fmt(spec.luminance_cd_m2, 4) << " cd/m^2 over "
      << fmt(spec.field_area_deg2, 4) << " deg^2, both eyes: " << fmt(pupil_formula_mm, 3)
      << " mm diameter\n# before this person's spread.\n";
  out << "# generated by catra's cohort generator, seed " << seed << ", member " << index << "\n";
  out << "name = \"" << m.id << "\"\n\n[optics]\npupil_radius_mm = " << fmt(pupil_radius_mm, 3) << "\n";
  const double removed = removed_share(m.log_straylight);
  for (const Draft& d : opacities) write_region(out, d, removed, spec.density_scale);
  write_observer(out, observer);
  m.eye_toml = out.str();

  auto eye = parse_eye_toml(m.eye_toml, "cohort member " + m.id, ".");
  CATRA_CHECK(eye.ok(), (eye.ok() ? std::string() : eye.error().message) + "\n" + m.eye_toml);
  m.eye = std::move(eye.value());
  return m;
}

// Reads an optional finite number that must pass `ok`, stating `rule` if not.
template <class Ok>
Status read_checked(ConfigTable& t, const std::string& key, double& out, Ok ok, const std::string& rule) {
  auto v = t.number(key);
  CATRA_TRY(v);
  if (!v.value()) return {};
  const double x = *v.value();
  if (!std::isfinite(x) || !ok(x)) return t.error(key, rule + " (got " + format_number(x) + ")");
  out = x;
  return {};
}

}  // namespace

const char* cataract_type_name(CataractType type) {
  for (const TypeName& t : kTypeNames) {
    if (t.type == type) return t.name;
  }
  CATRA_CHECK(false, "unhandled cataract type");
}

std::optional<CataractType> cataract_type_from_name(const std::string& name) {
  for (const TypeName& t : kTypeNames) {
    if (name == t.name) return t.type;
  }
  return std::nullopt;
}

double pupil_diameter_mm(double luminance_cd_m2, double field_area_deg2, double age_years, int eyes) {
  CATRA_CHECK(eyes == 1 || eyes == 2, "eyes must be 1 or 2");
  CATRA_CHECK(luminance_cd_m2 >= 0.0 && field_area_deg2 >= 0.0, "luminance and area must be >= 0");
  // M(e), Watson & Yellott 2012: M(1) = 0.1, M(2) = 1 (one eye adapted acts as
  // a tenth of the flux).
  const double m = eyes == 2 ? 1.0 : 0.1;
  const double f = luminance_cd_m2 * field_area_deg2 * m;
  const double x = std::pow(f / kStanleyDaviesFlux, kStanleyDaviesExponent);
  const double d_sd = 7.75 - 5.75 * (x / (x + 2.0));
  return d_sd + (age_years - kAgeReferenceYears) * (kAgeSlope - kAgeSlopePerMm * d_sd);
}

double healthy_log_straylight(double age_years) {
  return kClearLensLogS + std::log10(1.0 + std::pow(age_years / 65.0, 4.0));
}

Result<CohortSpec> parse_cohort(ConfigTable& table) {
  CohortSpec spec;
  auto files = table.strings("eye_files");
  CATRA_TRY(files);
  if (files.value()) {
    // Given eyes, resolved relative to the study file.
    const std::filesystem::path base = std::filesystem::path(table.file()).parent_path();
    for (const std::string& f : *files.value()) {
      const std::string path = (base / f).lexically_normal().string();
      auto eye = load_eye_file(path);
      if (!eye.ok()) return table.error("eye_files", eye.error().message);
      spec.eye_files.push_back(path);
    }
    if (spec.eye_files.empty()) return table.error("eye_files", "must name at least one eye file");
    if (table.has("size") || table.has("types")) {
      return table.error("eye_files", "a cohort is either given as eye files or drawn (size, types), not both");
    }
    spec.size = static_cast<int>(spec.eye_files.size());
  }
  auto size = table.integer("size");
  CATRA_TRY(size);
  if (size.value()) {
    if (*size.value() < 1) return table.error("size", "must be >= 1 (got " + std::to_string(*size.value()) + ")");
    spec.size = *size.value();
  }

  auto types = table.table("types");
  CATRA_TRY(types);
  if (types.value()) {
    ConfigTable& t = *types.value();
    std::map<CataractType, double> weights;
    double sum = 0.0;
    for (const TypeName& tn : kTypeNames) {
      double w = -1.0;
      CATRA_TRY(read_checked(t, tn.name, w, [](double x) { return x >= 0.0; }, "a weight must be >= 0"));
      if (w < 0.0) continue;  // absent
      weights[tn.type] = w;
      sum += w;
    }
    if (Status st = t.finish(); !st.ok()) {
      return Error{st.error().message + " (not a cataract type; known: " + known_type_names() + ")"};
    }
    if (!(sum > 0.0)) return table.error("types", "the weights must have a positive sum");
    spec.type_weights = std::move(weights);
  }

  auto ages = table.pair("age_years");
  CATRA_TRY(ages);
  if (ages.value()) {
    const auto [lo, hi] = *ages.value();
    if (!(lo > 0.0 && lo <= hi && hi <= 100.0)) {
      return table.error("age_years", "must be [min, max] with 0 < min <= max <= 100 (got [" + format_number(lo) +
                                          ", " + format_number(hi) + "])");
    }
    spec.age_min_years = lo;
    spec.age_max_years = hi;
  }

  const auto positive = [](double x) { return x > 0.0; };
  CATRA_TRY(read_checked(table, "luminance_cd_m2", spec.luminance_cd_m2, positive, "must be > 0"));
  CATRA_TRY(read_checked(table, "field_area_deg2", spec.field_area_deg2, positive, "must be > 0"));
  CATRA_TRY(read_checked(table, "observer_spread", spec.observer_spread, [](double x) { return x >= 0.0; },
                         "must be >= 0"));
  CATRA_TRY(read_checked(table, "density_scale", spec.density_scale, positive, "must be > 0"));
  auto model = table.string("observer_model");
  CATRA_TRY(model);
  if (model.value()) {
    const auto shape = psychometric_shape_from_name(*model.value());
    if (!shape) {
      return table.error("observer_model", "unknown psychometric model \"" + *model.value() + "\" (known: " +
                                               kPsychometricShapeNames + ")");
    }
    spec.observer_model = *shape;
  }
  CATRA_TRY(read_checked(table, "late_press_share", spec.late_press_share,
                         [](double x) { return x >= 0.0 && x <= 1.0; }, "must be in [0, 1]"));
  CATRA_TRY(read_checked(table, "first_brighter_bias", spec.first_brighter_bias,
                         [](double x) { return std::abs(x) <= 1.0; }, "must be in [-1, 1] ln units"));
  if (!spec.eye_files.empty() && (model.value() || table.has("late_press_share") || table.has("first_brighter_bias"))) {
    return table.error("eye_files", "given eyes carry their own [observer]: set model, late_press_share and "
                                    "first_brighter_bias in the eye files, not in the cohort");
  }
  CATRA_TRY(table.finish());
  return spec;
}

std::vector<CohortMember> draw_cohort(const CohortSpec& spec, std::uint64_t seed) {
  if (!spec.eye_files.empty()) {
    std::vector<CohortMember> given;
    for (std::size_t k = 0; k < spec.eye_files.size(); ++k) {
      auto eye = load_eye_file(spec.eye_files[k]);
      CATRA_CHECK(eye.ok(), "eye files are checked when the study file is read");
      CohortMember m;
      m.index = static_cast<int>(k);
      m.id = eye->name;
      // A given eye has no drawn type; "healthy" when it has no opacity.
      m.type = eye->regions.empty() ? CataractType::kHealthy : CataractType::kMixed;
      m.eye_toml = eye->source_text;
      m.eye = eye.value();
      if (spec.density_scale != 1.0) {
        for (Region& r : m.eye.regions) {
          const double absorbed = std::min(1.0, (1.0 - r.transmission - r.scatter) * spec.density_scale);
          r.scatter = std::min(1.0 - absorbed, r.scatter * spec.density_scale);
          r.transmission = std::max(0.0, 1.0 - absorbed - r.scatter);
        }
        m.eye_toml = eye_to_toml(m.eye, "given eye " + m.id + ", density x " + std::to_string(spec.density_scale));
      }
      given.push_back(std::move(m));
    }
    return given;
  }
  // parse_cohort's rules; a spec built in code must keep them too.
  CATRA_CHECK(spec.size >= 1, "cohort size must be >= 1");
  double total = 0.0;
  for (const auto& [type, w] : spec.type_weights) {
    CATRA_CHECK(w >= 0.0, "cohort type weights must be >= 0");
    total += w;
  }
  CATRA_CHECK(total > 0.0, "cohort type weights must have a positive sum");
  CATRA_CHECK(spec.age_min_years > 0.0 && spec.age_min_years <= spec.age_max_years && spec.age_max_years <= 100.0,
              "cohort ages must satisfy 0 < min <= max <= 100");
  CATRA_CHECK(spec.luminance_cd_m2 > 0.0 && spec.field_area_deg2 > 0.0, "pupil conditions must be > 0");
  CATRA_CHECK(spec.observer_spread >= 0.0 && spec.density_scale > 0.0, "spread >= 0 and density > 0");

  std::vector<CohortMember> members;
  members.reserve(static_cast<std::size_t>(spec.size));
  for (int k = 0; k < spec.size; ++k) members.push_back(draw_member(spec, seed, k));
  return members;
}

}  // namespace catra
