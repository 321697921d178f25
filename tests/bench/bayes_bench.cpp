// Strategy bayes: the time to choose the next question (Strategy::next(),
// which scores every candidate question by global look-ahead), on one core,
// over a session on e2-nuclear: the phone lattice (about 700 cells) and the
// DLP lattice (about 5,000 cells, 600 latent nodes). Reported as counters:
// mean, p95 and max milliseconds per choice, and the responses timed.
// Issue 5's goals: p95 <= 20 ms (phone), <= 100 ms (DLP); issue 11's: on
// the phone p95 <= 20 ms and max <= 100 ms at every pupil up to a dilated
// 4 mm radius (about 2,600 cells), so the phone also runs with the eye's
// pupil set to 2.6, 3.2 and 4 mm (nodes on every other cell: more than
// 1,300 nodes on a one-cell lattice); and with a drifting eye.
#include <algorithm>
#include <chrono>
#include <vector>

#include <benchmark/benchmark.h>

#include "display/layout/direct_display.h"
#include "engine/procedures/strategy.h"
#include "observers/eye.h"
#include "observers/standard_observer.h"

namespace catra {
namespace {

void BM_BayesNextQuestion(benchmark::State& state, const char* prototype, const char* eye_path, int max_responses,
                          double pupil_radius_mm, BayesPrior prior = BayesPrior::kSparse,
                          double drift_mm_per_sqrt_min = 0.0) {
  const Prototype p = *builtin_prototype(prototype);
  auto eye = load_eye_file(eye_path);
  if (!eye.ok()) {
    state.SkipWithError(eye.error().message.c_str());
    return;
  }
  if (pupil_radius_mm > 0.0) eye.value().pupil_radius_mm = pupil_radius_mm;
  eye.value().observer.drift_mm_per_sqrt_min = drift_mm_per_sqrt_min;
  std::vector<double> ms;
  for (auto _ : state) {
    SessionOptions o;
    o.strategy = "bayes";
    o.maps = measurable_maps(p);
    o.bayes.prior = prior;
    auto strategy = make_strategy(p, o);
    DirectDisplay display(p);
    StandardObserver observer(eye.value(), p, 1);
    for (int n = 0; n < max_responses; ++n) {
      const auto t0 = std::chrono::steady_clock::now();
      auto s = strategy.value()->next();
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      if (!s) break;
      Trial t;
      t.index = n;
      t.presented = display.present(*s);
      t.response = observer.respond(t.presented, n);
      t.session_time_s = observer.session_time_s();  // the drift model reads it
      strategy.value()->tell(t);
    }
  }
  std::sort(ms.begin(), ms.end());
  double sum = 0.0;
  for (double v : ms) sum += v;
  state.counters["mean_ms"] = sum / ms.size();
  state.counters["p95_ms"] = ms[static_cast<std::size_t>(0.95 * (ms.size() - 1))];
  state.counters["max_ms"] = ms.back();
  state.counters["responses"] = static_cast<double>(ms.size());
}

BENCHMARK_CAPTURE(BM_BayesNextQuestion, phone, "phone", CATRA_EYES_DIR "/e2-nuclear.toml", 400, 0.0)
    ->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_BayesNextQuestion, phone_pupil_2_6mm, "phone", CATRA_EYES_DIR "/e2-nuclear.toml", 400, 2.6)
    ->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_BayesNextQuestion, phone_pupil_3_2mm, "phone", CATRA_EYES_DIR "/e2-nuclear.toml", 400, 3.2)
    ->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_BayesNextQuestion, phone_pupil_4mm, "phone", CATRA_EYES_DIR "/e2-nuclear.toml", 400, 4.0)
    ->Iterations(1)->Unit(benchmark::kMillisecond);
// The density prior's links need Gauss-Hermite moments (bayes_link.cpp).
BENCHMARK_CAPTURE(BM_BayesNextQuestion, phone_density, "phone", CATRA_EYES_DIR "/e2-nuclear.toml", 400, 0.0,
                  BayesPrior::kDensity)
    ->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_BayesNextQuestion, phone_pupil_4mm_density, "phone", CATRA_EYES_DIR "/e2-nuclear.toml", 400, 4.0,
                  BayesPrior::kDensity)
    ->Iterations(1)->Unit(benchmark::kMillisecond);
// A drifting eye (0.2 mm per sqrt(minute)): after the first realignment
// every answer's noise reads the nodes around its cell (bayes_eye_offset.h).
BENCHMARK_CAPTURE(BM_BayesNextQuestion, phone_drift, "phone", CATRA_EYES_DIR "/e2-nuclear.toml", 600, 0.0,
                  BayesPrior::kSparse, 0.2)
    ->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_BayesNextQuestion, dlp_mask, "dlp_mask", CATRA_EYES_DIR "/e2-nuclear.toml", 200, 0.0)
    ->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace catra

BENCHMARK_MAIN();
