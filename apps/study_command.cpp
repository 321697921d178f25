// `catra study run FILE.toml --out DIR [--threads N]`: a whole study of
// simulated sessions and its analyses; under `mpirun -np N` each rank takes
// its share of the sessions and rank 0 writes the outputs.
// `catra study repeatability --sessions DIR... --out DIR`: the repeatability
// analysis of real session folders.
#include <unistd.h>

#include <cstdlib>
#include <iostream>

#ifdef CATRA_WITH_MPI
#include <mpi.h>
#endif

#include "apps/commands.h"
#include "studies/analyses.h"
#include "studies/study_file.h"
#include "studies/study_runner.h"

namespace catra {

namespace {

struct StudyArgs {
  std::string file;
  std::string out;
  int threads = 0;
  bool quiet = false;
  bool json = false;
  std::vector<std::string> sessions;
  std::string rep_out;
};

// MPI for the length of a command: initialised only when the study runs
// under a launcher (mpirun, srun), so other subcommands, and a study started
// by hand, never touch it: one rank, no MPI start-up, none of its
// allocations that outlive MPI_Finalize (which LeakSanitizer reports).
bool started_by_an_mpi_launcher() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE", "PMI_RANK"}) {
    if (std::getenv(v) != nullptr) return true;
  }
  return false;
}

class MpiScope {
 public:
  MpiScope() {
#ifdef CATRA_WITH_MPI
    if (!started_by_an_mpi_launcher()) return;
    active_ = true;
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
#endif
  }
  ~MpiScope() {
#ifdef CATRA_WITH_MPI
    if (active_) MPI_Finalize();
#endif
  }
  int rank() const { return rank_; }
  int size() const { return size_; }

 private:
  int rank_ = 0;
  int size_ = 1;
  bool active_ = false;
};

int run_study_command(const StudyArgs& a) {
  auto spec = load_study_file(a.file);
  if (!spec.ok()) {
    std::cerr << "catra study run: " << spec.error().message << "\n";
    return kExitBadInput;
  }
  if (a.threads < 0) {
    std::cerr << "catra study run: --threads: must be >= 0 (0 = every core)\n";
    return kExitBadInput;
  }
  MpiScope mpi;
  StudyRunOptions options;
  options.threads = a.threads;
  options.progress = !a.quiet && ::isatty(STDERR_FILENO);
  options.mpi_rank = mpi.rank();
  options.mpi_size = mpi.size();
  auto results = run_study(spec.value(), a.out, options);
  if (!results.ok()) {
    std::cerr << "catra study run: " << results.error().message << "\n";
    return kExitBadInput;
  }
  if (mpi.rank() != 0) return kExitOk;
  std::vector<std::string> written;
  nlohmann::ordered_json summary;
  if (Status s = write_analyses(spec.value(), results.value(), a.out, &written, &summary); !s.ok()) {
    std::cerr << "catra study run: " << s.error().message << "\n";
    return kExitFailure;
  }
  if (!a.quiet) {
    std::cout << "catra study: " << spec->name << ": " << results->results.size() << " sessions";
    if (results->resumed > 0) std::cout << " (" << results->resumed << " from an earlier run)";
    if (mpi.size() > 1) std::cout << " on " << mpi.size() << " ranks";
    std::cout << "\nwrote\n";
    for (const std::string& w : written) std::cout << "  " << w << "\n";
    std::cout << "  " << a.out << "/jobs/ (one record per session), " << a.out << "/cohort/ (eye files)\n";
  }
  return kExitOk;
}

int run_repeatability_command(const StudyArgs& a) {
  std::vector<std::string> written;
  nlohmann::ordered_json summary;
  if (Status s = write_session_repeatability(a.sessions, a.rep_out, &written, &summary); !s.ok()) {
    std::cerr << "catra study repeatability: " << s.error().message << "\n";
    return kExitBadInput;
  }
  if (a.json) {
    // Machine-readable: the summary and the files, one JSON object on stdout.
    auto out = summary;
    out["written"] = written;
    std::cout << out.dump() << "\n";
  } else if (!a.quiet) {
    std::cout << summary.dump(2) << "\nwrote\n";
    for (const std::string& w : written) std::cout << "  " << w << "\n";
  }
  return kExitOk;
}

}  // namespace

CommandRun add_study_command(CLI::App& app) {
  auto a = std::make_shared<StudyArgs>();
  CLI::App* cmd = app.add_subcommand("study", "Studies of simulated cohorts: speed against accuracy, repeatability, "
                                              "screening, stability sweeps, the paper's validation");
  cmd->require_subcommand(1);
  CLI::App* run = cmd->add_subcommand("run", "Run a study file's sessions (threads, or MPI ranks under mpirun) and "
                                             "write its CSV, JSON summary and charts; rerun with the same --out to resume");
  run->add_option("file", a->file, "Study file (TOML; examples in studies/)")->required();
  run->add_option("--out", a->out, "Output folder")->required();
  run->add_option("--threads", a->threads, "Worker threads (0: every core)")->check(CLI::NonNegativeNumber)->capture_default_str();
  run->add_flag("--quiet", a->quiet, "Print nothing on success, no progress bar");
  CLI::App* rep = cmd->add_subcommand("repeatability", "Repeatability (Bland-Altman, coefficient of repeatability, ICC) "
                                                       "of real sessions; sessions of the same eye are one subject");
  rep->add_option("--sessions", a->sessions, "Session folders (each with maps.json)")->required()->expected(2, -1);
  rep->add_option("--out", a->rep_out, "Output folder")->required();
  rep->add_flag("--quiet", a->quiet, "Print nothing on success");
  rep->add_flag("--json", a->json, "Print the summary and the files written as one JSON object on stdout, nothing else");
  return [a, run, rep]() {
    if (run->parsed()) return run_study_command(*a);
    if (rep->parsed()) return run_repeatability_command(*a);
    return kExitBadInput;
  };
}

}  // namespace catra
