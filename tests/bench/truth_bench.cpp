// Speed of the pieces a session and a study lean on: a footprint mean, the
// truth maps of an eye, and a whole simulated `paper` session.
#include <benchmark/benchmark.h>

#include "display/layout/direct_display.h"
#include "engine/procedures/strategy.h"
#include "engine/session/session_log.h"
#include "engine/optics/geometry.h"
#include "observers/camera_observer.h"
#include "observers/lens_field.h"
#include "observers/standard_observer.h"
#include "observers/truth_maps.h"
#include "studies/study_file.h"
#include "studies/study_runner.h"

namespace catra {
namespace {

void BM_FootprintMeans(benchmark::State& state) {
  const Eye eye = default_eye();
  // Straddling the nucleus's soft edge: the quadrature path, not the exact one.
  for (auto _ : state) benchmark::DoNotOptimize(footprint_means(eye, {0.9, 0.3}, 0.29));
}
BENCHMARK(BM_FootprintMeans);

void BM_TruthMaps(benchmark::State& state, const char* prototype) {
  const Eye eye = default_eye();
  const Prototype p = *builtin_prototype(prototype);
  for (auto _ : state) benchmark::DoNotOptimize(truth_maps(eye, p));
}
BENCHMARK_CAPTURE(BM_TruthMaps, phone, "phone")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TruthMaps, dlp_mask, "dlp_mask")->Unit(benchmark::kMillisecond);

// A whole paper session on the default eye and the phone, without the log.
void BM_PaperSessionPhone(benchmark::State& state) {
  const Eye eye = default_eye();
  const Prototype p = *builtin_prototype("phone");
  SessionOptions o;
  o.strategy = "paper";
  o.maps = measurable_maps(p);
  for (auto _ : state) {
    auto strategy = make_strategy(p, o);
    DirectDisplay display(p);
    StandardObserver observer(eye, p, 1);
    int n = 0;
    while (auto s = strategy.value()->next()) {
      Trial t;
      t.index = n;
      t.presented = display.present(*s);
      t.response = observer.respond(t.presented, n++);
      strategy.value()->tell(t);
    }
    state.counters["responses"] = n;
  }
}
BENCHMARK(BM_PaperSessionPhone)->Unit(benchmark::kMillisecond);

// Sessions per second on one core: strategy `paper` on the phone over a
// cohort of the speed-accuracy study's kind (truth maps and scoring included),
// the figure docs/evaluation.md states.
void BM_StudySessionsPaperPhone(benchmark::State& state) {
  auto spec = parse_study_toml(R"(
name = "bench"
strategies = ["paper"]
prototypes = ["phone"]
analyses = ["screening"]
[cohort]
size = 12
types = { nuclear = 0.3, cortical = 0.2, posterior_subcapsular = 0.15, mixed = 0.1, scratch = 0.05, uniform = 0.05, healthy = 0.15 }
)", "bench.toml");
  const std::vector<StudyJob> jobs = plan_jobs(spec.value());
  const std::vector<CohortMember> cohort = cohort_for(spec.value(), -1);
  std::size_t sessions = 0;
  for (auto _ : state) {
    for (const StudyJob& job : jobs) benchmark::DoNotOptimize(run_job(spec.value(), job, cohort[job.member]));
    sessions += jobs.size();
  }
  state.counters["sessions_per_s"] = benchmark::Counter(static_cast<double>(sessions), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_StudySessionsPaperPhone)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace catra

namespace catra {
namespace {

// The camera observer's trial (issue 14: aim <= 20 ms): each task on the
// default eye through the dual LCD, a beam over the nucleus's edge.
void BM_CameraTrial(benchmark::State& state, Task task) {
  const Prototype p = *builtin_prototype("dual_lcd");
  CameraObserver camera(default_eye(), p, 1);
  Presented pr;
  pr.stimulus.task = task;
  pr.stimulus.ring_radius_mm = 1.5;
  pr.stimulus.contrast = 0.2;
  pr.stimulus.model_beta = 0.3;
  pr.stimulus.model_sigma_deg = 1.0;
  pr.lens_xy_mm = {0.9, 0.3};
  pr.reference_lens_xy_mm = {-0.5, 0.0};
  pr.beam_radius_mm = pr.reference_beam_radius_mm = beam_radius_mm(p, 0);
  int k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(camera.respond(pr, k++));
}
BENCHMARK_CAPTURE(BM_CameraTrial, pupil, Task::kPupil)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CameraTrial, scan, Task::kScan)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CameraTrial, brightness, Task::kBrightness)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CameraTrial, contrast, Task::kContrast)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CameraTrial, psf, Task::kPsf)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace catra

BENCHMARK_MAIN();
