// QUEST+ from an installed catra: a Weibull threshold in dB found by 64
// questions to a simulated observer whose threshold is -20 dB.
#include <cmath>
#include <cstdio>
#include <random>

#include "planner/grid_posterior.h"
#include "planner/psychometric.h"

int main() {
  using namespace catra::planner;
  auto f = make_psychometric("weibull_db");
  if (!f.ok()) return std::fprintf(stderr, "%s\n", f.error().message.c_str()), 1;
  GridSpec spec;
  std::vector<double> thresholds, intensities;
  for (int t = -40; t <= 0; ++t) thresholds.push_back(t);
  for (int x = -40; x <= 0; ++x) intensities.push_back(x);
  spec.parameters = {{"threshold", thresholds}, {"slope", {3.5}}, {"lower_asymptote", {0.5}}, {"lapse_rate", {0.02}}};
  spec.stimuli = {{"intensity", intensities}};
  spec.outcomes = {"correct", "incorrect"};
  auto post = GridPosterior::create(*f.value(), spec);
  if (!post.ok()) return std::fprintf(stderr, "%s\n", post.error().message.c_str()), 1;
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 64; ++trial) {
    const StimulusChoice c = post->next();
    const double x = c.stimulus[0];
    const double p = 0.5 + (1.0 - 0.5 - 0.02) * (1.0 - std::exp(-std::pow(10.0, 3.5 * (x + 20.0) / 20.0)));
    if (!post->update(c.stimulus, u(rng) < p ? 0 : 1).ok()) return 1;
  }
  const double estimate = post->mean(0);
  std::printf("threshold %.2f dB (true -20), sd %.2f\n", estimate, post->sd(0));
  return std::abs(estimate + 20.0) < 5.0 ? 0 : 1;
}
