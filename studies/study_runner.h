// Running a study: every (cohort member, prototype, strategy, repetition,
// sweep value) is one job, a whole simulated session scored against the truth
// at each budget. Jobs run on a thread pool (`threads`), and under MPI each
// rank takes the jobs whose index modulo the number of ranks is its own, rank
// 0 gathering the results. A job's result depends on its index alone (its
// seeds derive from the study seed and the job), so the outputs are
// byte-identical whatever the number of threads or ranks.
//
// Each finished job is saved as DIR/jobs/job-NNNNNN.json (whole or not at
// all); running the same study again with the same DIR picks up where it
// stopped. DIR/study.toml keeps the study file: another study in the same DIR
// is refused.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/base/error.h"
#include "engine/core/map_set.h"
#include "engine/session/folder_lock.h"
#include "studies/cohort.h"
#include "studies/study_file.h"

namespace catra {

struct StudyJob {
  int index = 0;
  int member = 0;
  int prototype = 0;
  int strategy = 0;
  int repetition = 0;
  int sweep = -1;  // index into the sweep's values, -1 without a sweep
  std::uint64_t seed = 0;
};

std::vector<StudyJob> plan_jobs(const StudySpec& spec);

// The cohort for one sweep value (density changes how it is drawn; the other
// parameters change each eye after drawing). `sweep` is -1 without a sweep.
std::vector<CohortMember> cohort_for(const StudySpec& spec, int sweep);

struct StudyRunOptions {
  int threads = 0;        // 0: every core
  bool progress = false;  // a progress bar on stderr
  int mpi_rank = 0;
  int mpi_size = 1;
};

struct StudyResults {
  std::vector<StudyJob> jobs;
  std::vector<nlohmann::ordered_json> results;  // one per job, in job order (rank 0 only)
  int resumed = 0;                              // jobs taken from an earlier run
  // Rank 0: the study folder's lock, held while these results live, so that
  // the analyses are written under it too.
  FolderLock lock;
};

// The headline figures of a map set as a study records them: opacity area
// and centroid, mean attenuation in the opacity, cataract_present, pupil.
nlohmann::ordered_json estimate_summary(const MapSet& maps);

// One job: the session, its checkpoints, the truth. Pure: the same job gives
// the same record.
nlohmann::ordered_json run_job(const StudySpec& spec, const StudyJob& job, const CohortMember& member);

Result<StudyResults> run_study(const StudySpec& spec, const std::string& out_dir, const StudyRunOptions& options);

}  // namespace catra
