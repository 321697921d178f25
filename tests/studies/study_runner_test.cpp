// Studies end to end through the real binary: outputs byte-identical across
// thread counts and MPI ranks, a stopped study resumes, study files are
// checked, and each analysis writes its tables.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "studies/study_file.h"
#include "studies/study_runner.h"
#include "tests/test_support.h"

namespace catra {
namespace {

const char* kTinyStudy = R"(
name = "tiny"
description = "a small study for tests"
seed = 11
strategies = ["paper", "quest"]
prototypes = ["phone", "dual_lcd"]
repetitions = 2
analyses = ["speed_accuracy", "repeatability", "screening", "paper_replication"]
[budgets]
responses = [20, 100, 400]
minutes = [1, 4]
[cohort]
size = 4
types = { nuclear = 0.5, healthy = 0.25, scratch = 0.25 }
age_years = [60, 80]
)";

// Every text output of a study folder (CSV, JSON, job records, chart data),
// by relative path.
std::map<std::string, std::string> text_outputs(const std::string& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string ext = e.path().extension().string();
    if (ext == ".csv" || ext == ".json" || ext == ".dat" || ext == ".toml") {
      out[std::filesystem::relative(e.path(), dir).string()] = test::read_text(e.path().string());
    }
  }
  return out;
}

// The tiny study run once with one thread (t1) is every test's reference. It
// is a shared fixture (test_support.h): made by the first test process that
// needs it and read by the rest, not made again by each. Each test writes
// into its own dir_.
class Study : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = test::temp_dir("study");
    const std::string fixture = test::shared_fixture("study-tiny", kTinyStudy, [](const std::string& d) {
      test::write_text(d + "/tiny.toml", kTinyStudy);
      auto r = test::run_catra("study run " + d + "/tiny.toml --out " + d + "/t1 --threads 1 --quiet");
      EXPECT_EQ(r.exit_code, 0) << r.err;
      return r.exit_code == 0;
    });
    ASSERT_FALSE(fixture.empty());
    file_ = fixture + "/tiny.toml";
    t1_ = fixture + "/t1";
  }
  static std::string dir_, file_, t1_;
};
std::string Study::dir_, Study::file_, Study::t1_;

TEST_F(Study, WritesEveryAnalysis) {
  for (const char* f : {"sessions.csv", "summary.json", "speed_accuracy.csv", "repeatability.csv", "screening.csv",
                        "paper_replication.csv", "speed_accuracy_dice_vs_responses.png",
                        "speed_accuracy_dice_vs_responses.svg", "screening_roc.png", "study.toml"}) {
    EXPECT_TRUE(std::filesystem::exists(t1_ + "/" + f)) << f;
  }
  // 4 members x 2 prototypes x 2 strategies x 2 repetitions sessions, each an eye file away from a rerun.
  const auto summary = nlohmann::json::parse(test::read_text(t1_ + "/summary.json"));
  EXPECT_EQ(summary["sessions"], 32);
  int eyes = 0;
  for (const auto& e : std::filesystem::directory_iterator(t1_ + "/cohort")) eyes += e.path().extension() == ".toml";
  EXPECT_EQ(eyes, 4);
  // sessions.csv: a header and one row per session and checkpoint (3 + 2 budgets + final).
  std::ifstream csv(t1_ + "/sessions.csv");
  int lines = 0;
  for (std::string l; std::getline(csv, l);) ++lines;
  EXPECT_EQ(lines, 1 + 32 * 6);
}

TEST_F(Study, ByteIdenticalWhateverTheThreadCount) {
  auto r = test::run_catra("study run " + file_ + " --out " + dir_ + "/t2 --threads 2 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(text_outputs(t1_), text_outputs(dir_ + "/t2"));
}

TEST_F(Study, ByteIdenticalUnderMpiWithTwoRanks) {
  if (std::system("command -v mpirun >/dev/null 2>&1") != 0) GTEST_SKIP() << "mpirun is not installed";
  const std::string cmd = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun --oversubscribe -np 2 " +
                          std::string(CATRA_BINARY) + " study run " + file_ + " --out " + dir_ +
                          "/mpi --threads 1 --quiet > " + dir_ + "/mpi.log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << test::read_text(dir_ + "/mpi.log");
  EXPECT_EQ(text_outputs(t1_), text_outputs(dir_ + "/mpi"));
}

TEST_F(Study, AStoppedStudyPicksUpWhereItStopped) {
  // The state a stop leaves: some job records written, the rest not, no analyses.
  const std::string part = dir_ + "/partial";
  std::filesystem::copy(t1_, part, std::filesystem::copy_options::recursive);
  int removed = 0;
  for (const auto& e : std::filesystem::directory_iterator(part + "/jobs")) {
    if ((removed++) % 2 == 0) std::filesystem::remove(e.path());
  }
  for (const char* f : {"sessions.csv", "summary.json", "speed_accuracy.csv"}) std::filesystem::remove(part + "/" + f);
  auto r = test::run_catra("study run " + file_ + " --out " + part + " --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("16 from an earlier run"), std::string::npos) << r.out;
  EXPECT_EQ(text_outputs(t1_), text_outputs(part));
}

// `sh -c COMMAND` in a process group of its own, in the background.
pid_t spawn_group(const std::string& command) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setsid();
    ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

std::map<std::string, std::string> job_records(const std::string& dir) {
  std::map<std::string, std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir + "/jobs", ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("job-", 0) == 0) out[name] = test::read_text(e.path().string());
  }
  return out;
}

// Waits (up to a minute) until the study in `dir` has written `count` records.
void wait_for_records(const std::string& dir, std::size_t count) {
  for (int waited = 0; waited < 3000 && job_records(dir).size() < count; ++waited) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

// The live processes whose command line names `dir` (a study's --out), this
// one aside. A process that has exited (a zombie) has an empty command line
// and has released its files, the folder's lock among them.
std::vector<pid_t> processes_naming(const std::string& dir) {
  std::vector<pid_t> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/proc", ec)) {
    const std::string name = e.path().filename().string();
    if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(name));
    if (pid == ::getpid()) continue;
    std::ifstream in(e.path() / "cmdline", std::ios::binary);
    std::string cmdline((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (cmdline.find(dir) != std::string::npos) out.push_back(pid);
  }
  return out;
}

// Kills every process still running the study in `dir` and waits (up to 30
// s) until none is left. A SIGKILLed rank takes a moment to exit, and
// mpirun's ranks need not share its process group: until they are gone they
// hold the folder's lock, and a rerun is refused, rightly, as "in use".
void kill_what_is_left(const std::string& dir) {
  for (int waited = 0; waited < 300; ++waited) {
    const std::vector<pid_t> left = processes_naming(dir);
    if (left.empty()) return;
    for (pid_t p : left) ::kill(p, SIGKILL);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ADD_FAILURE() << "processes of the study in " << dir << " still running 30 s after SIGKILL";
}

// Issue 12: a study killed part-way (SIGKILL, every process of it) loses no
// session it had finished: the rerun keeps each record byte for byte and ends
// with the outputs of an uninterrupted run.
void expect_kill_loses_nothing(const std::string& dir, const std::string& file, const std::string& reference,
                               const std::string& command, const std::string& kill_what) {
  const pid_t group = spawn_group(command);
  wait_for_records(dir, 4);
  if (kill_what == "rank 1") {
    // One rank alone: the process whose environment says it is rank 1.
    const std::string find = "for p in $(pgrep -f -- '" + dir + "'); do tr '\\0' '\\n' < /proc/$p/environ 2>/dev/null | "
                             "grep -qx OMPI_COMM_WORLD_RANK=1 && kill -9 $p && echo killed; done";
    FILE* f = ::popen(find.c_str(), "r");
    char buf[64] = {};
    const bool killed = f && std::fgets(buf, sizeof buf, f) != nullptr;
    if (f) ::pclose(f);
    ASSERT_TRUE(killed) << "rank 1 not found";
  } else {
    ::kill(-group, SIGKILL);
  }
  int status = 0;
  ::waitpid(group, &status, 0);
  ::kill(-group, SIGKILL);  // whatever is left of it
  kill_what_is_left(dir);
  const auto before = job_records(dir);
  ASSERT_GE(before.size(), 4u);
  ASSERT_LT(before.size(), 32u) << "the study ended before it was killed";
  auto r = test::run_catra("study run " + file + " --out " + dir + " --threads 2 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto after = job_records(dir);
  for (const auto& [name, text] : before) EXPECT_EQ(after.at(name), text) << name;
  EXPECT_EQ(text_outputs(reference), text_outputs(dir));
}

TEST_F(Study, AKilledStudyLosesNoFinishedSession) {
  const std::string dir = dir_ + "/killed-threads";
  expect_kill_loses_nothing(dir, file_, t1_,
                            std::string(CATRA_BINARY) + " study run " + file_ + " --out " + dir + " --threads 2 --quiet",
                            "all");
}

TEST_F(Study, AKilledMpiStudyLosesNoFinishedSession) {
  if (std::system("command -v mpirun >/dev/null 2>&1") != 0) GTEST_SKIP() << "mpirun is not installed";
  for (const char* what : {"all", "rank 1"}) {
    const std::string dir = dir_ + "/killed-mpi-" + std::string(what == std::string("all") ? "all" : "rank1");
    expect_kill_loses_nothing(dir, file_, t1_,
                              "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun --oversubscribe -np 2 " +
                                  std::string(CATRA_BINARY) + " study run " + file_ + " --out " + dir +
                                  " --threads 1 --quiet >/dev/null 2>&1",
                              what);
  }
}

// While one run has the folder, a second is refused and names it.
TEST_F(Study, ASecondRunOfTheSameFolderIsRefused) {
  const std::string dir = dir_ + "/locked";
  const pid_t group = spawn_group(std::string(CATRA_BINARY) + " study run " + file_ + " --out " + dir +
                                  " --threads 1 --quiet");
  wait_for_records(dir, 1);
  auto r = test::run_catra("study run " + file_ + " --out " + dir + " --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("the study is in use by process"), std::string::npos) << r.err;
  ::kill(-group, SIGKILL);
  int status = 0;
  ::waitpid(group, &status, 0);
}

TEST_F(Study, RefusesAnotherStudyInTheSameFolder) {
  // A copy of t1, so that the shared fixture is never a study's --out.
  const std::string t1 = dir_ + "/t1";
  std::filesystem::copy(t1_, t1, std::filesystem::copy_options::recursive);
  const std::string other = test::write_text(dir_ + "/other.toml", std::string(kTinyStudy) + "\n# changed\n");
  auto r = test::run_catra("study run " + other + " --out " + t1 + " --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("different study"), std::string::npos) << r.err;
}

TEST_F(Study, RepeatabilityOfRealSessionFolders) {
  // Two sessions of the same eye are two measurements of one subject; the
  // subjects may have different numbers of sessions (issue 12: the first
  // subject's count once fixed k and the rest were dropped).
  std::string dirs;
  for (const char* eye : {"e2-nuclear", "e4-psc"}) {
    for (int seed : {1, 2, 3}) {
      if (seed == 3 && std::string(eye) == "e2-nuclear") continue;
      const std::string out = dir_ + "/real/" + eye + "-" + std::to_string(seed);
      // 80 answers, not a whole session (a fifth of the time): what is
      // checked is how sessions are grouped into subjects, not the values.
      auto s = test::run_catra("screen --quiet --eye " + test::eye_path(eye) + " --seed " + std::to_string(seed) +
                               " --max-responses 80 --out " + out);
      ASSERT_EQ(s.exit_code, 0) << s.err;
      dirs += " " + out;
    }
  }
  auto r = test::run_catra("study repeatability --quiet --sessions" + dirs + " --out " + dir_ + "/real/rep");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto summary = nlohmann::json::parse(test::read_text(dir_ + "/real/rep/summary.json"));
  ASSERT_FALSE(summary["repeatability"].empty());
  EXPECT_EQ(summary["repeatability"][0]["subjects"], 2);
  EXPECT_EQ(summary["repeatability"][0]["sessions"], 5);
  EXPECT_EQ(summary["repeatability"][0]["single_session_subjects"], 0);
  EXPECT_NEAR(summary["repeatability"][0]["repeats"].get<double>(), (5.0 - 13.0 / 5.0) / 1.0, 1e-12);  // k0
}

TEST(StudyFile, RulesNameTheKey) {
  auto bad = [](const std::string& text, const std::string& needle) {
    auto s = parse_study_toml(text, "s.toml");
    ASSERT_FALSE(s.ok()) << text;
    EXPECT_NE(s.error().message.find(needle), std::string::npos) << s.error().message;
  };
  const std::string cohort = "[cohort]\nsize = 2\n";
  bad("analyses = [\"speed_accuracy\"]\n" + cohort, "`name`");
  bad("name = \"x\"\n" + cohort, "`analyses`");
  bad("name = \"x\"\nanalyses = [\"nonsense\"]\n" + cohort, "unknown analysis");
  bad("name = \"x\"\nanalyses = [\"repeatability\"]\n" + cohort, "`repetitions`");
  bad("name = \"x\"\nanalyses = [\"speed_accuracy\"]\n" + cohort, "`budgets`");
  bad("name = \"x\"\nanalyses = [\"stability\"]\n" + cohort, "`stability`");
  bad("name = \"x\"\nanalyses = [\"screening\"]\nstrategies = [\"magic\"]\n" + cohort, "`strategies`");
  bad("name = \"x\"\nanalyses = [\"screening\"]\nprototypes = [\"nowhere\"]\n" + cohort, "`prototypes`");
  bad("name = \"x\"\nanalyses = [\"screening\"]\n", "`cohort`");
  bad("name = \"x\"\nanalyses = [\"screening\"]\nsurprise = 1\n" + cohort, "`surprise`");
  bad("name = \"x\"\nanalyses = [\"stability\"]\n[stability]\nparameter = \"lapse_rate\"\nvalues = [2.0]\n" + cohort,
      "`stability.values`");
  bad("name = \"x\"\nanalyses = [\"stability\"]\n[stability]\nparameter = \"mood\"\nvalues = [1]\n" + cohort,
      "`stability.parameter`");
  bad("name = \"x\"\nanalyses = [\"speed_accuracy\"]\n[budgets]\nresponses = [0.5]\n" + cohort, "`budgets.responses`");
  // Fuzzing found a budget beyond int (UndefinedBehaviorSanitizer: the cast);
  // tests/fuzz/regressions/study/ keeps the input.
  bad("name = \"x\"\nanalyses = [\"speed_accuracy\"]\n[budgets]\nresponses = [25, 333333333333350]\n" + cohort,
      "`budgets.responses`: must be whole numbers in 1 .. 1000000");
  const std::string screening = "name = \"x\"\nanalyses = [\"screening\"]\n" + cohort;
  bad(screening + "[session]\nbayes_prior = \"flat\"\n", "`session.bayes_prior`");
  bad(screening + "[session]\nbayes_inference = \"magic\"\n", "`session.bayes_inference`");
  bad(screening + "[session]\ntargets = \"attenuation=2\"\n", "`session.targets`");
  bad(screening + "[session]\ntargets = \"size=0.1\"\n", "`session.targets`");
  bad(screening + "[session]\ncatch_every = 1\n", "`session.catch_every`");
  bad(screening + "[session]\ncatch_every = -4\n", "`session.catch_every`");
  // Issue 12: the session options are checked against every prototype when
  // the file is read, under the file's own names (they once stopped the run
  // with an internal error, exit 134, at its first session).
  bad(screening + "[session]\nscan_points = 2\n", "s.toml: key `session.scan_points`: must be 0 (every cell) or at least 4");
  bad(screening + "[session]\nopacity_criterion = 1.5\n", "key `session.opacity_criterion`: must be in (0, 1)");
  bad(screening + "[session]\nscan_dwell_s = 0\n", "key `session.scan_dwell_s`: must be > 0 seconds");
  bad(screening + "[session]\nmaps = \"psf\"\n", "key `session.maps`: ");
  bad(screening + "[session]\nmaps = \"opacity,nonsense\"\n", "key `session.maps`: unknown map \"nonsense\"");
  bad(screening + "[session]\ntargets = \"opacity=2\"\n", "key `session.targets`: opacity: must be in (0, 1)");
  const std::string dir = test::temp_dir("study-bad-session");
  const std::string file = test::write_text(dir + "/bad.toml", screening + "[session]\nscan_points = 2\n");
  auto r = test::run_catra("study run " + file + " --out " + dir + "/out --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("`session.scan_points`"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("--scan-points"), std::string::npos) << r.err;
}

TEST(StudyFile, SessionTableTakesTheBayesOptions) {
  auto s = parse_study_toml(
      "name = \"x\"\nanalyses = [\"screening\"]\n[cohort]\nsize = 2\n[session]\nbayes_prior = \"density\"\n"
      "bayes_inference = \"linearised\"\ntargets = \"attenuation=0.03\"\ncatch_every = 20\nscan_dwell_s = 0.8\n",
      "s.toml");
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s.value().session.bayes.prior, BayesPrior::kDensity);
  EXPECT_EQ(s.value().session.bayes.inference, BayesInference::kLinearised);
  EXPECT_EQ(s.value().session.bayes.target_attenuation_sd, 0.03);
  EXPECT_EQ(s.value().session.bayes.catch_every, 20);
  EXPECT_EQ(s.value().session.scan_dwell_s, 0.8);
}

TEST(StudyFile, EveryExampleStudyParses) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(CATRA_TEST_DATA) + "/../../studies")) {
    if (e.path().extension() != ".toml") continue;
    auto s = load_study_file(e.path().string());
    EXPECT_TRUE(s.ok()) << e.path() << ": " << (s.ok() ? "" : s.error().message);
    ++n;
  }
  EXPECT_GE(n, 5);
}

TEST(StudyJobs, SeedsDependOnPersonRepetitionAndSweepOnly) {
  auto spec = parse_study_toml(kTinyStudy, "tiny.toml");
  ASSERT_TRUE(spec.ok()) << spec.error().message;
  const std::vector<StudyJob> jobs = plan_jobs(spec.value());
  ASSERT_EQ(jobs.size(), 32u);
  for (const StudyJob& a : jobs) {
    for (const StudyJob& b : jobs) {
      const bool same_person = a.member == b.member && a.repetition == b.repetition;
      EXPECT_EQ(a.seed == b.seed, same_person);
    }
  }
}

}  // namespace
}  // namespace catra
