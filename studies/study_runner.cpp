#include "studies/study_runner.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#ifdef CATRA_WITH_MPI
#include <mpi.h>
#endif

#include <glm/geometric.hpp>

#include "display/direct_display.h"
#include "engine/core/atomic_file.h"
#include "engine/core/rng.h"
#include "engine/maps/score.h"
#include "engine/optics/prototype.h"
#include "engine/session/session_runner.h"
#include "observers/eye_toml.h"
#include "observers/standard_observer.h"
#include "observers/truth_maps.h"

namespace catra {

using nlohmann::ordered_json;

std::vector<StudyJob> plan_jobs(const StudySpec& spec) {
  std::vector<StudyJob> jobs;
  const int sweeps = spec.sweep ? static_cast<int>(spec.sweep->values.size()) : 0;
  for (int wi = 0; wi < std::max(sweeps, 1); ++wi) {
    const int w = sweeps ? wi : -1;
    for (int m = 0; m < spec.cohort.size; ++m) {
      for (int p = 0; p < static_cast<int>(spec.prototypes.size()); ++p) {
        for (int s = 0; s < static_cast<int>(spec.strategies.size()); ++s) {
          for (int r = 0; r < spec.repetitions; ++r) {
            StudyJob j;
            j.index = static_cast<int>(jobs.size());
            j.member = m;
            j.prototype = p;
            j.strategy = s;
            j.repetition = r;
            j.sweep = w;
            // The session seed: the same person, repetition and sweep value get
            // the same randomness whatever the prototype or strategy (common
            // random numbers make the comparisons sharper).
            j.seed = mix64(mix64(mix64(spec.seed ^ 0x5eedULL) + static_cast<std::uint64_t>(m)) +
                           static_cast<std::uint64_t>(r) * 1000003ULL + static_cast<std::uint64_t>(w + 1) * 7919ULL) >>
                     12;
            jobs.push_back(j);
          }
        }
      }
    }
  }
  return jobs;
}

std::vector<CohortMember> cohort_for(const StudySpec& spec, int sweep) {
  CohortSpec cs = spec.cohort;
  if (sweep >= 0 && spec.sweep->parameter == "density") cs.density_scale = spec.sweep->values[sweep];
  std::vector<CohortMember> cohort = draw_cohort(cs, spec.seed);
  if (sweep >= 0 && spec.sweep->parameter != "density") {
    for (CohortMember& m : cohort) {
      const Status s = apply_sweep(spec.sweep->parameter, spec.sweep->values[sweep], m.eye);
      CATRA_CHECK(s.ok(), "sweep parameters are checked when the study file is read");
      m.eye_toml = eye_to_toml(m.eye, "cohort member " + m.id + ", " + spec.sweep->parameter + " = " +
                                          format_number(spec.sweep->values[sweep]));
    }
  }
  return cohort;
}

namespace {

}  // namespace

ordered_json estimate_summary(const MapSet& m) {
  const std::optional<double> mean_attenuation = mean_attenuation_in_opacity(m);
  ordered_json e;
  e["opacity_area_mm2"] = m.summary.opacity_area_mm2;
  e["centroid_mm"] = m.summary.opacity_centroid_mm
                         ? ordered_json::array({m.summary.opacity_centroid_mm->x, m.summary.opacity_centroid_mm->y})
                         : ordered_json(nullptr);
  e["mean_attenuation_opaque"] = mean_attenuation ? ordered_json(*mean_attenuation) : ordered_json(nullptr);
  e["cataract_p"] = m.summary.cataract_p;
  e["cataract_present"] = m.summary.cataract_decision;
  if (!m.summary.cataract_outcome.empty()) e["cataract_outcome"] = m.summary.cataract_outcome;
  e["pupil_radius_mm"] = m.pupil_radius_mm.mean;
  return e;
}

namespace {

ordered_json checkpoint(const char* kind, double budget, const MapSet& maps, const MapSet& truth) {
  ordered_json c;
  c["kind"] = kind;
  c["budget"] = budget;
  int total = 0;
  for (const auto& [task, n] : *maps.responses) total += n;
  c["responses"] = total;
  c["minutes"] = maps.duration_s / 60.0;
  ordered_json score = score_to_json(score_maps(maps, truth));
  score.erase("responses");
  score.erase("duration_s");
  c["score"] = std::move(score);
  c["estimate"] = estimate_summary(maps);
  c["warnings"] = maps.summary.warnings;
  return c;
}

}  // namespace

ordered_json run_job(const StudySpec& spec, const StudyJob& job, const CohortMember& member) {
  const Prototype proto = load_prototype(spec.prototypes[job.prototype]).value();
  SessionOptions options = spec.session;
  options.strategy = spec.strategies[job.strategy];
  options.seed = job.seed;
  if (options.maps.empty()) options.maps = measurable_maps(proto);
  if (!spec.run_to_end && !spec.budget_responses.empty()) options.max_responses = spec.budget_responses.back();
  const MapSet truth = truth_maps(member.eye, proto, options.opacity_criterion);

  auto strategy = make_strategy(proto, options);
  CATRA_CHECK(strategy.ok(), "strategies are checked when the study file is read");
  DirectDisplay display(proto);
  StandardObserver observer(member.eye, proto, options.seed);
  SessionRunner runner(*strategy.value(), display, observer, nullptr, options);

  ordered_json checkpoints = ordered_json::array();
  std::size_t next_r = 0, next_m = 0;
  auto on_progress = [&](const SessionProgress& p) {
    while (next_r < spec.budget_responses.size() && p.responses >= spec.budget_responses[next_r]) {
      checkpoints.push_back(checkpoint("responses", spec.budget_responses[next_r++], runner.current_maps(), truth));
    }
    while (next_m < spec.budget_minutes.size() && p.session_time_s >= 60.0 * spec.budget_minutes[next_m]) {
      checkpoints.push_back(checkpoint("minutes", spec.budget_minutes[next_m++], runner.current_maps(), truth));
    }
  };
  auto result = runner.run(on_progress);
  CATRA_CHECK(result.ok(), "a session without a log cannot fail to write");
  const MapSet& final_maps = result.value().maps;
  // Budgets the session never reached: it had ended, and its final answer stands.
  while (next_r < spec.budget_responses.size()) checkpoints.push_back(checkpoint("responses", spec.budget_responses[next_r++], final_maps, truth));
  while (next_m < spec.budget_minutes.size()) checkpoints.push_back(checkpoint("minutes", spec.budget_minutes[next_m++], final_maps, truth));
  checkpoints.push_back(checkpoint("final", 0.0, final_maps, truth));

  ordered_json j;
  j["job"] = job.index;
  j["member"] = member.id;
  j["member_index"] = member.index;
  j["type"] = cataract_type_name(member.type);
  j["age_years"] = member.age_years;
  j["log_straylight"] = member.log_straylight;
  // The length of a scratch's line, so its width can be read off the map
  // (the paper's 0.5 mm contact-lens scratch, section 5).
  if (member.type == CataractType::kScratch) {
    double length = 0.0, width = 0.0;
    for (const Region& r : member.eye.regions) {
      for (std::size_t k = 0; k + 1 < r.points_mm.size(); ++k) length += glm::length(r.points_mm[k + 1] - r.points_mm[k]);
      width = std::max(width, r.width_mm);
    }
    j["scratch_length_mm"] = length;
    j["scratch_width_mm"] = width;
  }
  j["prototype"] = proto.name;
  j["strategy"] = options.strategy;
  j["repetition"] = job.repetition;
  j["sweep_parameter"] = spec.sweep ? ordered_json(spec.sweep->parameter) : ordered_json(nullptr);
  j["sweep_value"] = job.sweep >= 0 ? ordered_json(spec.sweep->values[job.sweep]) : ordered_json(nullptr);
  j["seed"] = options.seed;
  j["stop_reason"] = result.value().maps.stop_reason;
  j["truth"] = estimate_summary(truth);
  j["checkpoints"] = std::move(checkpoints);
  // Per-cell final estimates over the truly opaque cells, for analyses that
  // compare spots (the paper's validation is spot by spot).
  std::map<Cell, const CellMaps*> est;
  for (const CellMaps& c : final_maps.cells) est[c.cell] = &c;
  ordered_json cells = ordered_json::array();
  for (const CellMaps& t : truth.cells) {
    if (t.p_opaque < 0.5) continue;
    auto it = est.find(t.cell);
    ordered_json c;
    c["i"] = t.cell.i;
    c["j"] = t.cell.j;
    c["a_true"] = t.attenuation->mean;
    const CellMaps* e = it == est.end() ? nullptr : it->second;
    c["a_est"] = (e && e->attenuation) ? ordered_json(e->attenuation->mean) : ordered_json(nullptr);
    c["p_opaque"] = e ? e->p_opaque : 0.0;
    auto put = [&](const char* key, const std::optional<Estimate>& v) { c[key] = v ? ordered_json(v->mean) : ordered_json(nullptr); };
    put("beta_true", t.psf_beta);
    put("sigma_true", t.psf_sigma_deg);
    put("contrast_true", t.contrast_threshold);
    put("beta_est", e ? e->psf_beta : std::nullopt);
    put("sigma_est", e ? e->psf_sigma_deg : std::nullopt);
    put("contrast_est", e ? e->contrast_threshold : std::nullopt);
    cells.push_back(std::move(c));
  }
  j["opaque_cells"] = std::move(cells);
  return j;
}

namespace {

std::string job_path(const std::string& dir, int index) {
  char name[64];
  std::snprintf(name, sizeof name, "/jobs/job-%06d.json", index);
  return dir + name;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A progress bar with the time left, on a terminal only.
class ProgressBar {
 public:
  ProgressBar(bool enabled, int total, int already) : enabled_(enabled), total_(total), done_(already), start_done_(already) {}
  void tick() {
    ++done_;
    if (!enabled_) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const int fresh = done_ - start_done_;
    const double left = fresh > 0 ? elapsed / fresh * (total_ - done_) : 0.0;
    const int width = 30;
    const int filled = total_ ? width * done_ / total_ : width;
    std::fprintf(stderr, "\r  [%s%s] %d/%d sessions, about %dm%02ds left ", std::string(filled, '#').c_str(),
                 std::string(width - filled, '.').c_str(), done_, total_, static_cast<int>(left) / 60,
                 static_cast<int>(left) % 60);
    if (done_ == total_) std::fprintf(stderr, "\n");
  }

 private:
  bool enabled_;
  int total_;
  int done_;
  int start_done_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace

Result<StudyResults> run_study(const StudySpec& spec, const std::string& dir, const StudyRunOptions& options) {
  StudyResults out;
  out.jobs = plan_jobs(spec);
  const int n = static_cast<int>(out.jobs.size());
  const bool root = options.mpi_rank == 0;

  // The study's folder: the same study resumes, another one is refused.
  std::vector<char> done(n, 0);
  if (root) {
    std::error_code ec;
    std::filesystem::create_directories(dir + "/jobs", ec);
    if (ec) return Error{"--out " + dir + ": cannot create the folder: " + ec.message()};
    const std::string kept = dir + "/study.toml";
    if (std::filesystem::exists(kept)) {
      if (read_file(kept) != spec.source_text) {
        return Error{"--out " + dir + ": holds the results of a different study file (" + kept +
                     "); choose another --out"};
      }
    } else {
      CATRA_TRY(write_file_atomically(kept, spec.source_text));
    }
    for (int k = 0; k < n; ++k) done[k] = std::filesystem::exists(job_path(dir, k)) ? 1 : 0;
  }
#ifdef CATRA_WITH_MPI
  if (options.mpi_size > 1) MPI_Bcast(done.data(), n, MPI_CHAR, 0, MPI_COMM_WORLD);
#endif

  // Cohorts per sweep value, drawn once.
  const int sweeps = spec.sweep ? static_cast<int>(spec.sweep->values.size()) : 0;
  std::vector<std::vector<CohortMember>> cohorts;
  if (sweeps == 0) {
    cohorts.push_back(cohort_for(spec, -1));
  } else {
    for (int w = 0; w < sweeps; ++w) cohorts.push_back(cohort_for(spec, w));
  }
  if (root) {
    // Every member as an eye file, to rerun any session by hand.
    for (int w = 0; w < static_cast<int>(cohorts.size()); ++w) {
      const std::string sub = dir + "/cohort" + (sweeps ? "/" + spec.sweep->parameter + "-" + format_number(spec.sweep->values[w]) : "");
      std::error_code ec;
      std::filesystem::create_directories(sub, ec);
      for (const CohortMember& m : cohorts[w]) {
        const std::string path = sub + "/" + m.id + ".toml";
        if (!std::filesystem::exists(path)) CATRA_TRY(write_file_atomically(path, m.eye_toml));
      }
    }
  }

  std::vector<int> mine;
  for (int k = 0; k < n; ++k) {
    if (k % options.mpi_size == options.mpi_rank && !done[k]) mine.push_back(k);
  }
  int resumed = 0;
  for (char d : done) resumed += d;
  out.resumed = resumed;

  std::vector<std::string> computed(n);
  std::atomic<std::size_t> next{0};
  std::mutex progress_mutex;
  ProgressBar bar(options.progress && root, n, resumed);
  auto worker = [&]() {
    for (std::size_t k; (k = next++) < mine.size();) {
      const StudyJob& job = out.jobs[mine[k]];
      const CohortMember& member = cohorts[job.sweep < 0 ? 0 : job.sweep][job.member];
      const std::string text = run_job(spec, job, member).dump() + "\n";
      computed[job.index] = text;
      if (root) {
        const Status s = write_file_atomically(job_path(dir, job.index), text);
        if (!s.ok()) std::fprintf(stderr, "catra study: %s\n", s.error().message.c_str());
      }
      std::lock_guard<std::mutex> lock(progress_mutex);
      bar.tick();
    }
  };
  int threads = options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::max(1, std::min<int>(threads, static_cast<int>(mine.size())));
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();

#ifdef CATRA_WITH_MPI
  if (options.mpi_size > 1) {
    // Every other rank sends its results to rank 0: a count, then (index, text).
    if (root) {
      for (int r = 1; r < options.mpi_size; ++r) {
        int count = 0;
        MPI_Recv(&count, 1, MPI_INT, r, 1, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        for (int c = 0; c < count; ++c) {
          int index = 0, length = 0;
          MPI_Recv(&index, 1, MPI_INT, r, 2, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
          MPI_Recv(&length, 1, MPI_INT, r, 3, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
          std::string text(static_cast<std::size_t>(length), '\0');
          MPI_Recv(text.data(), length, MPI_CHAR, r, 4, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
          CATRA_TRY(write_file_atomically(job_path(dir, index), text));
          computed[index] = std::move(text);
        }
      }
    } else {
      const int count = static_cast<int>(mine.size());
      MPI_Send(&count, 1, MPI_INT, 0, 1, MPI_COMM_WORLD);
      for (int index : mine) {
        const int length = static_cast<int>(computed[index].size());
        MPI_Send(&index, 1, MPI_INT, 0, 2, MPI_COMM_WORLD);
        MPI_Send(&length, 1, MPI_INT, 0, 3, MPI_COMM_WORLD);
        MPI_Send(computed[index].data(), length, MPI_CHAR, 0, 4, MPI_COMM_WORLD);
      }
    }
  }
#endif
  if (!root) return out;

  // All results, from this run and earlier ones, in job order.
  for (int k = 0; k < n; ++k) {
    const std::string text = computed[k].empty() ? read_file(job_path(dir, k)) : computed[k];
    auto j = nlohmann::ordered_json::parse(text, nullptr, false);
    if (j.is_discarded()) return Error{job_path(dir, k) + ": not valid JSON (delete it to rerun that session)"};
    out.results.push_back(std::move(j));
  }
  return out;
}

}  // namespace catra
