// Speed of the pieces a session and a study lean on: a footprint mean, the
// truth maps of an eye, and a whole simulated `paper` session.
#include <benchmark/benchmark.h>

#include "display/direct_display.h"
#include "engine/procedures/strategy.h"
#include "engine/session/session_log.h"
#include "observers/lens_field.h"
#include "observers/standard_observer.h"
#include "observers/truth_maps.h"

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

}  // namespace
}  // namespace catra

BENCHMARK_MAIN();
