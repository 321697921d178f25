#include "studies/study_file.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "engine/core/config_table.h"
#include "engine/optics/prototype.h"

namespace catra {

const char* analysis_name(Analysis a) {
  switch (a) {
    case Analysis::kSpeedAccuracy: return "speed_accuracy";
    case Analysis::kRepeatability: return "repeatability";
    case Analysis::kScreening: return "screening";
    case Analysis::kStability: return "stability";
    case Analysis::kPaperReplication: return "paper_replication";
  }
  return "?";
}

namespace {

const std::vector<std::string> kSweepParameters = {"lapse_rate",     "drift_mm_per_sqrt_min", "pupil_radius_mm",
                                                   "density",        "halo_width_deg",        "stiles_crawford_rho"};

Result<std::vector<double>> number_list(ConfigTable& t, const std::string& key) {
  std::vector<double> out;
  auto v = t.numbers(key);
  CATRA_TRY(v);
  if (v.value()) out = *v.value();
  return out;
}

}  // namespace

Status apply_sweep(const std::string& parameter, double value, Eye& eye) {
  ObserverParams& o = eye.observer;
  if (parameter == "lapse_rate") {
    o.lapse_rate = value;
  } else if (parameter == "drift_mm_per_sqrt_min") {
    o.drift_mm_per_sqrt_min = value;
  } else if (parameter == "pupil_radius_mm") {
    eye.pupil_radius_mm = value;
  } else if (parameter == "halo_width_deg") {
    for (Region& r : eye.regions) {
      if (r.scatter > 0.0) r.scatter_sigma_deg = value;
    }
  } else if (parameter == "stiles_crawford_rho") {
    o.stiles_crawford_rho = value;
  } else if (parameter != "density") {
    return Error{"stability.parameter: unknown parameter \"" + parameter + "\""};
  }
  return {};
}

Result<StudySpec> parse_study_toml(const std::string& text, const std::string& label) {
  auto parsed = parse_toml_text(text, label);
  CATRA_TRY(parsed);
  ConfigTable t(parsed.value(), label, "");
  StudySpec s;
  s.source_text = text;
  auto name = t.required_string("name");
  CATRA_TRY(name);
  s.name = name.value();
  auto desc = t.string("description");
  CATRA_TRY(desc);
  s.description = desc.value().value_or("");
  auto seed = t.integer("seed");
  CATRA_TRY(seed);
  if (seed.value()) {
    if (*seed.value() < 0) return t.error("seed", "must be >= 0");
    s.seed = static_cast<std::uint64_t>(*seed.value());
  }

  auto strategies = t.strings("strategies");
  CATRA_TRY(strategies);
  s.strategies = strategies.value().value_or(std::vector<std::string>{"paper"});
  if (s.strategies.empty()) return t.error("strategies", "must name at least one strategy");
  const std::vector<std::string> known = strategy_names();
  for (const std::string& st : s.strategies) {
    if (std::find(known.begin(), known.end(), st) == known.end()) {
      return t.error("strategies", "unknown or not yet built strategy \"" + st + "\"");
    }
  }
  auto prototypes = t.strings("prototypes");
  CATRA_TRY(prototypes);
  s.prototypes = prototypes.value().value_or(std::vector<std::string>{"phone"});
  if (s.prototypes.empty()) return t.error("prototypes", "must name at least one prototype");
  for (const std::string& p : s.prototypes) {
    auto proto = load_prototype(p);
    if (!proto.ok()) return t.error("prototypes", proto.error().message);
  }
  auto observer = t.string("observer");
  CATRA_TRY(observer);
  s.observer = observer.value().value_or("simulated");
  if (s.observer != "simulated" && s.observer != "camera") {
    return t.error("observer", "must be \"simulated\" or \"camera\" (got \"" + s.observer + "\")");
  }
  auto reps = t.integer("repetitions");
  CATRA_TRY(reps);
  s.repetitions = reps.value().value_or(1);
  if (s.repetitions < 1) return t.error("repetitions", "must be >= 1");

  auto analyses = t.strings("analyses");
  CATRA_TRY(analyses);
  if (!analyses.value() || analyses.value()->empty()) return t.error("analyses", "is required (a list of analyses)");
  for (const std::string& a : *analyses.value()) {
    bool found = false;
    for (Analysis k : {Analysis::kSpeedAccuracy, Analysis::kRepeatability, Analysis::kScreening,
                       Analysis::kStability, Analysis::kPaperReplication}) {
      if (a == analysis_name(k)) {
        s.analyses.insert(k);
        found = true;
      }
    }
    if (!found) {
      return t.error("analyses", "unknown analysis \"" + a +
                                     "\" (known: speed_accuracy, repeatability, screening, stability, paper_replication)");
    }
  }
  if (s.analyses.count(Analysis::kRepeatability) && s.repetitions < 2) {
    return t.error("repetitions", "the repeatability analysis needs at least 2 repetitions");
  }

  auto budgets = t.table("budgets");
  CATRA_TRY(budgets);
  if (budgets.value()) {
    ConfigTable& b = *budgets.value();
    auto r = number_list(b, "responses");
    CATRA_TRY(r);
    for (double x : r.value()) {
      // Bounded (fuzzing found 3.3e14, which no int holds): no session is a million answers long.
      if (!(x >= 1.0 && x <= 1e6) || x != std::floor(x)) {
        return b.error("responses", "must be whole numbers in 1 .. 1000000");
      }
      s.budget_responses.push_back(static_cast<int>(x));
    }
    auto m = number_list(b, "minutes");
    CATRA_TRY(m);
    for (double x : m.value()) {
      if (!(x > 0.0)) return b.error("minutes", "must be > 0");
      s.budget_minutes.push_back(x);
    }
    std::sort(s.budget_responses.begin(), s.budget_responses.end());
    std::sort(s.budget_minutes.begin(), s.budget_minutes.end());
    auto to_end = b.boolean("run_to_end");
    CATRA_TRY(to_end);
    s.run_to_end = to_end.value().value_or(true);
    CATRA_TRY(b.finish());
  }
  if (s.analyses.count(Analysis::kSpeedAccuracy) && s.budget_responses.empty() && s.budget_minutes.empty()) {
    return t.error("budgets", "speed_accuracy needs budgets.responses or budgets.minutes");
  }

  auto cohort = t.table("cohort");
  CATRA_TRY(cohort);
  if (!cohort.value()) return t.error("cohort", "is required");
  auto cs = parse_cohort(*cohort.value());
  CATRA_TRY(cs);
  s.cohort = cs.value();

  auto stab = t.table("stability");
  CATRA_TRY(stab);
  if (stab.value()) {
    ConfigTable& st = *stab.value();
    StabilitySweep sw;
    auto p = st.required_string("parameter");
    CATRA_TRY(p);
    sw.parameter = p.value();
    if (std::find(kSweepParameters.begin(), kSweepParameters.end(), sw.parameter) == kSweepParameters.end()) {
      return st.error("parameter", "unknown parameter \"" + sw.parameter +
                                       "\" (known: lapse_rate, drift_mm_per_sqrt_min, pupil_radius_mm, density, "
                                       "halo_width_deg, stiles_crawford_rho)");
    }
    auto v = number_list(st, "values");
    CATRA_TRY(v);
    sw.values = v.value();
    if (sw.values.empty()) return st.error("values", "is required (the swept values)");
    for (double x : sw.values) {
      const bool ok = (sw.parameter == "lapse_rate" && x >= 0 && x <= 1) ||
                      (sw.parameter == "drift_mm_per_sqrt_min" && x >= 0) ||
                      (sw.parameter == "pupil_radius_mm" && x >= 0.5 && x <= 4.5) ||
                      (sw.parameter == "density" && x > 0) || (sw.parameter == "halo_width_deg" && x > 0) ||
                      (sw.parameter == "stiles_crawford_rho" && x >= 0);
      if (!ok) return st.error("values", "value " + format_number(x) + " is out of range for " + sw.parameter);
    }
    CATRA_TRY(st.finish());
    s.sweep = sw;
  }
  if (s.analyses.count(Analysis::kStability) && !s.sweep) {
    return t.error("stability", "the stability analysis needs a [stability] table (parameter, values)");
  }

  auto session = t.table("session");
  CATRA_TRY(session);
  if (session.value()) {
    ConfigTable& se = *session.value();
    auto sp = se.integer("scan_points");
    CATRA_TRY(sp);
    s.session.scan_points = sp.value().value_or(0);
    auto crit = se.number("opacity_criterion");
    CATRA_TRY(crit);
    s.session.opacity_criterion = crit.value().value_or(0.2);
    auto dwell = se.number("scan_dwell_s");
    CATRA_TRY(dwell);
    s.session.scan_dwell_s = dwell.value().value_or(s.session.scan_dwell_s);
    auto screen = se.boolean("screen");
    CATRA_TRY(screen);
    s.session.screen = screen.value().value_or(false);
    auto maps = se.string("maps");
    CATRA_TRY(maps);
    if (maps.value()) {
      auto mk = parse_map_kinds(*maps.value());
      if (!mk.ok()) return se.error("maps", mk.error().message);
      s.session.maps = mk.value();
    }
    // Strategy bayes's own options, as on the command line.
    auto read_named = [&se](const char* key, auto parse, auto& out) -> Status {
      auto text = se.string(key);
      CATRA_TRY(text);
      if (!text.value()) return {};
      auto v = parse(*text.value());
      if (!v.ok()) return se.error(key, v.error().message);
      out = v.value();
      return {};
    };
    CATRA_TRY(read_named("bayes_prior", parse_bayes_prior, s.session.bayes.prior));
    CATRA_TRY(read_named("bayes_inference", parse_bayes_inference, s.session.bayes.inference));
    auto catches = se.integer("catch_every");
    CATRA_TRY(catches);
    s.session.bayes.catch_every = static_cast<int>(catches.value().value_or(0));
    auto min_area = se.number("min_opacity_mm2");
    CATRA_TRY(min_area);
    s.session.bayes.min_opacity_mm2 = min_area.value().value_or(0.1);
    auto targets = se.string("targets");
    CATRA_TRY(targets);
    if (targets.value()) {
      if (Status st = parse_targets(*targets.value(), s.session.bayes); !st.ok()) {
        return se.error("targets", st.error().message);
      }
    }
    CATRA_TRY(se.finish());
  }
  // The session options against every prototype of the study, now rather
  // than in the middle of its run, named as the file names them (issue 12:
  // a bad value here once stopped the run with an internal error).
  const std::string file = t.file();
  const OptionNamer study_key = [&file](const std::string& field) { return file + ": key `session." + field + "`"; };
  for (const std::string& p : s.prototypes) {
    const Prototype proto = load_prototype(p).value();
    SessionOptions o = s.session;
    if (o.maps.empty()) o.maps = measurable_maps(proto);
    if (Status st = o.validate(proto, study_key); !st.ok()) {
      return Error{st.error().message + (s.prototypes.size() > 1 ? " (prototype " + proto.name + ")" : "")};
    }
  }
  CATRA_TRY(t.finish());
  return s;
}

Result<StudySpec> load_study_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path + ": cannot be read (missing or not readable)"};
  std::ostringstream text;
  text << in.rdbuf();
  return parse_study_toml(text.str(), path);
}

}  // namespace catra
