// QUEST+ speed: one next-stimulus search after an update, on the two grids
// that the questplus Python package is usually timed on (about 5 ms and
// 50 ms there). Each iteration updates (O(parameter points)) and then
// searches (O(parameter points x stimuli x outcomes)); the search dominates.
#include <benchmark/benchmark.h>

#include "planner/grid_posterior.h"
#include "planner/psychometric.h"

namespace catra::planner {
namespace {

std::vector<double> range(double lo, double hi, double step) {
  std::vector<double> v;
  for (int i = 0; lo + i * step <= hi + 1e-9; ++i) v.push_back(lo + i * step);
  return v;
}

GridSpec threshold_slope_lapse() {
  GridSpec s;
  s.parameters = {{"threshold", range(-40, 0, 1)},
                  {"slope", {2, 3, 4, 5}},
                  {"lower_asymptote", {0.5}},
                  {"lapse_rate", {0, 0.01, 0.02, 0.03, 0.04}}};
  s.stimuli = {{"intensity", range(-40, 0, 1)}};
  s.outcomes = {"correct", "incorrect"};
  return s;
}

// 11 x 11 x 5 = 605 parameter points; 21 x 13 x 2 = 546 stimuli.
GridSpec csf() {
  GridSpec s;
  s.parameters = {{"c0", range(-60, -40, 2)},     {"cf", range(0.8, 1.8, 0.1)}, {"cw", range(0, 1, 0.25)},
                  {"min_thresh", {-50}},          {"slope", {3}},               {"lower_asymptote", {0.5}},
                  {"lapse_rate", {0.01}}};
  s.stimuli = {{"contrast", range(-40, 0, 2)}, {"spatial_freq", range(0, 24, 2)}, {"temporal_freq", {0, 8}}};
  s.outcomes = {"correct", "incorrect"};
  return s;
}

void run(benchmark::State& state, const std::string& fname, GridSpec spec) {
  auto f = std::move(make_psychometric(fname)).value();
  auto created = GridPosterior::create(*f, std::move(spec));
  if (!created.ok()) {
    state.SkipWithError(created.error().message.c_str());
    return;
  }
  GridPosterior q = std::move(created).value();
  q.update_index(q.next().index, 0);
  int k = 0;
  for (auto _ : state) {
    q.update_index(q.stimulus_points() / 2, k);
    k ^= 1;
    benchmark::DoNotOptimize(q.next());
  }
  state.counters["param_points"] = static_cast<double>(q.parameter_points());
  state.counters["stimuli"] = static_cast<double>(q.stimulus_points());
}

void BM_QuestNextThresholdSlopeLapse(benchmark::State& state) { run(state, "weibull_db", threshold_slope_lapse()); }
void BM_QuestNextThresholdSlopeLapsePsiMarginal(benchmark::State& state) {
  GridSpec s = threshold_slope_lapse();
  s.marginalise = {"lapse_rate"};
  run(state, "weibull_db", s);
}
void BM_QuestNextCsf(benchmark::State& state) { run(state, "csf_weibull_db", csf()); }
void BM_QuestCreateCsf(benchmark::State& state) {
  auto f = std::move(make_psychometric("csf_weibull_db")).value();
  for (auto _ : state) benchmark::DoNotOptimize(GridPosterior::create(*f, csf()));
}

BENCHMARK(BM_QuestNextThresholdSlopeLapse)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_QuestNextThresholdSlopeLapsePsiMarginal)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_QuestNextCsf)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_QuestCreateCsf)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace catra::planner

BENCHMARK_MAIN();
