#include "studies/study_runner.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <functional>
#include <optional>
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

#include "display/layout/direct_display.h"
#include "engine/core/atomic_file.h"
#include "engine/core/rng.h"
#include "engine/maps/score.h"
#include "engine/optics/prototype.h"
#include "engine/session/folder_lock.h"
#include "engine/session/session_runner.h"
#include "observers/eye_toml.h"
#include "observers/camera_observer.h"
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
  StandardObserver standard(member.eye, proto, options.seed);
  CameraObserver camera(member.eye, proto, options.seed);
  Observer& observer = spec.observer == "camera" ? static_cast<Observer&>(camera) : static_cast<Observer&>(standard);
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
  j["observer"] = spec.observer;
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
    if (done_ == total_) {
      std::fprintf(stderr, "\n");
      ended_ = true;
    }
  }
  // Ends the bar's line if it stopped short of the total (a failed write).
  void finish() {
    if (enabled_ && done_ > start_done_ && !ended_) std::fprintf(stderr, "\n");
    ended_ = true;
  }

 private:
  bool enabled_;
  int total_;
  int done_;
  int start_done_;
  bool ended_ = false;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

#ifdef CATRA_WITH_MPI
// Work sharing across ranks (issue 12): rank 0 hands out one job at a time
// and writes each finished session the moment it arrives, so a killed run,
// or one killed rank, loses only the sessions in flight, and a slow rank
// simply takes fewer jobs. Only each rank's main thread calls MPI
// (MPI_THREAD_FUNNELED).
//
// A worker rank's message to rank 0 (tag kTagFromWorker) is an int job
// index followed by that job's record: index >= 0 a finished job (and a
// request for the next), kAsk a request alone, kFinished the rank is done.
// Rank 0 answers each request (tag kTagToWorker) with a job index, or -1
// when none is left.
constexpr int kTagFromWorker = 21;
constexpr int kTagToWorker = 22;
constexpr int kAsk = -1;
constexpr int kFinished = -2;

void send_to_root(int index, const std::string& text) {
  std::string message(sizeof(int) + text.size(), '\0');
  std::memcpy(message.data(), &index, sizeof(int));
  std::memcpy(message.data() + sizeof(int), text.data(), text.size());
  MPI_Send(message.data(), static_cast<int>(message.size()), MPI_BYTE, 0, kTagFromWorker, MPI_COMM_WORLD);
}

int receive_job() {
  int job = -1;
  MPI_Recv(&job, 1, MPI_INT, 0, kTagToWorker, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return job;
}

// A worker rank: `threads` jobs in flight, each asked for as the last ends.
void serve_as_worker_rank(int threads, const std::function<std::string(int)>& run) {
  std::mutex m;
  std::condition_variable cv;
  std::deque<int> todo;
  std::deque<std::pair<int, std::string>> finished;
  bool closed = false;
  int in_flight = 0;
  for (int t = 0; t < threads; ++t) {
    send_to_root(kAsk, "");
    const int job = receive_job();
    if (job < 0) break;
    todo.push_back(job);
    ++in_flight;
  }
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&]() {
      for (;;) {
        int job;
        {
          std::unique_lock<std::mutex> lock(m);
          cv.wait(lock, [&] { return closed || !todo.empty(); });
          if (todo.empty()) return;
          job = todo.front();
          todo.pop_front();
        }
        std::string text = run(job);
        {
          std::lock_guard<std::mutex> lock(m);
          finished.emplace_back(job, std::move(text));
        }
        cv.notify_all();
      }
    });
  }
  while (in_flight > 0) {
    std::pair<int, std::string> done;
    {
      std::unique_lock<std::mutex> lock(m);
      cv.wait(lock, [&] { return !finished.empty(); });
      done = std::move(finished.front());
      finished.pop_front();
    }
    --in_flight;
    send_to_root(done.first, done.second);
    const int job = receive_job();
    if (job >= 0) {
      {
        std::lock_guard<std::mutex> lock(m);
        todo.push_back(job);
      }
      ++in_flight;
      cv.notify_all();
    }
  }
  {
    std::lock_guard<std::mutex> lock(m);
    closed = true;
  }
  cv.notify_all();
  for (std::thread& t : pool) t.join();
  send_to_root(kFinished, "");
}

// Rank 0's main thread while its own workers run: answers the other ranks
// until each has said it is finished. Polls (1 ms) rather than blocking in
// MPI_Recv, which would spin a core that rank 0's workers need.
void serve_as_root(int ranks, const std::function<int()>& take, const std::function<void(int, std::string)>& record) {
  int finished_ranks = 0;
  while (finished_ranks < ranks - 1) {
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(MPI_ANY_SOURCE, kTagFromWorker, MPI_COMM_WORLD, &flag, &status);
    if (!flag) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      continue;
    }
    int bytes = 0;
    MPI_Get_count(&status, MPI_BYTE, &bytes);
    std::string message(static_cast<std::size_t>(bytes), '\0');
    MPI_Recv(message.data(), bytes, MPI_BYTE, status.MPI_SOURCE, kTagFromWorker, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    int index = kAsk;
    std::memcpy(&index, message.data(), sizeof(int));
    if (index == kFinished) {
      ++finished_ranks;
      continue;
    }
    if (index >= 0) record(index, message.substr(sizeof(int)));
    const int job = take();
    MPI_Send(&job, 1, MPI_INT, status.MPI_SOURCE, kTagToWorker, MPI_COMM_WORLD);
  }
}
#endif

}  // namespace

Result<StudyResults> run_study(const StudySpec& spec, const std::string& dir, const StudyRunOptions& options) {
  StudyResults out;
  out.jobs = plan_jobs(spec);
  const int n = static_cast<int>(out.jobs.size());
  const bool root = options.mpi_rank == 0;

  // The study's folder, locked for this run (one writer; issue 12): the same
  // study resumes, another one is refused. Rank 0 alone touches it; the
  // others learn from it whether to go on, and which jobs are done.
  std::vector<char> done(n, 0);
  Status setup;
  if (root) {
    setup = [&]() -> Status {
      std::error_code ec;
      std::filesystem::create_directories(dir + "/jobs", ec);
      if (ec) return Error{"--out " + dir + ": cannot create the folder: " + ec.message()};
      auto lock = FolderLock::acquire(dir, "study");
      if (!lock.ok()) return Error{"--out " + lock.error().message};
      out.lock = std::move(lock).value();
      const std::string kept = dir + "/study.toml";
      if (std::filesystem::exists(kept)) {
        if (read_file(kept) != spec.source_text) {
          return Error{"--out " + dir + ": holds the results of a different study file (" + kept +
                       "); choose another --out"};
        }
      } else {
        CATRA_TRY(write_file_atomically(kept, spec.source_text));
      }
      // A run killed while writing a record leaves its partial copy
      // (write_file_atomically); the record itself is then missing, and the
      // job reruns. The copies go.
      remove_partial_files(dir + "/jobs");
      for (int k = 0; k < n; ++k) done[k] = std::filesystem::exists(job_path(dir, k)) ? 1 : 0;
      return {};
    }();
  }
#ifdef CATRA_WITH_MPI
  if (options.mpi_size > 1) {
    int go = setup.ok() ? 1 : 0;
    MPI_Bcast(&go, 1, MPI_INT, 0, MPI_COMM_WORLD);
    if (!go) return root ? setup.error() : Error{"rank 0 could not start the study (it says why)"};
    MPI_Bcast(done.data(), n, MPI_CHAR, 0, MPI_COMM_WORLD);
  }
#endif
  CATRA_TRY(setup);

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

  std::vector<int> pending;
  for (int k = 0; k < n; ++k) {
    if (!done[k]) pending.push_back(k);
  }
  out.resumed = n - static_cast<int>(pending.size());
  auto run_one = [&](int index) {
    const StudyJob& job = out.jobs[index];
    const CohortMember& member = cohorts[job.sweep < 0 ? 0 : job.sweep][job.member];
    return run_job(spec, job, member).dump() + "\n";
  };
  int threads = options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::max(1, threads);

#ifdef CATRA_WITH_MPI
  if (!root) {
    serve_as_worker_rank(threads, run_one);
    return out;
  }
#endif

  // Rank 0: its own threads and (under MPI) the other ranks take jobs from
  // one queue; each finished session is written at once. A write that fails
  // (a full disk) stops new jobs from starting and is reported at the end.
  std::vector<std::string> computed(n);
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  auto take = [&]() -> int {
    if (failed) return -1;
    const std::size_t k = next++;
    return k < pending.size() ? pending[k] : -1;
  };
  std::mutex record_mutex;
  std::optional<Error> write_error;
  ProgressBar bar(options.progress, n, out.resumed);
  auto record = [&](int index, std::string text) {
    const Status s = write_file_atomically(job_path(dir, index), text);
    std::lock_guard<std::mutex> lock(record_mutex);
    if (!s.ok()) {
      failed = true;
      if (!write_error) write_error = s.error();
      return;
    }
    computed[index] = std::move(text);
    bar.tick();
  };
  auto worker = [&]() {
    for (int k; (k = take()) >= 0;) record(k, run_one(k));
  };
  std::vector<std::thread> pool;
  const int local = std::min<int>(threads, static_cast<int>(pending.size()));
  for (int t = 0; t < local; ++t) pool.emplace_back(worker);
#ifdef CATRA_WITH_MPI
  if (options.mpi_size > 1) serve_as_root(options.mpi_size, take, record);
#endif
  for (std::thread& t : pool) t.join();
  bar.finish();
  if (write_error) {
    return Error{write_error->message + " (the sessions finished before it are kept; rerun with the same --out "
                                        "once the problem is fixed)"};
  }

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
