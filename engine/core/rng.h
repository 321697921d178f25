// The one random-number type of catra (architecture.md, "Decisions taken").
//
// Every stream is derived from (seed, stream, component) and nothing else, so a
// result never depends on the clock, a global, or the number of threads. The
// engine is std::mt19937_64, whose output sequence the C++ standard fixes; the
// distributions are built here from its raw 64-bit words through Boost.Math
// quantiles (not std:: distributions, whose algorithms differ between standard
// libraries), so the same seed gives the same draws on every platform.
#pragma once

#include <cstdint>
#include <random>

namespace catra {

// Named components, so that adding a new consumer of randomness never shifts
// the draws of an existing one.
enum class RngComponent : std::uint64_t {
  kObserverResponse = 1,
  kObserverTiming = 2,
  kObserverDrift = 3,
  kStrategy = 4,
  kCohort = 5,
  kCameraNoise = 6,  // observers/camera_observer.cpp: the sensor's photon and read noise
};

class Rng {
 public:
  Rng(std::uint64_t seed, std::uint64_t stream, RngComponent component);

  // Uniform on the open interval (0, 1): never exactly 0 or 1.
  double uniform();
  // Standard normal, by the inverse CDF of one uniform.
  double normal();
  // Log-normal with the given mean and coefficient of variation.
  double lognormal_mean_cv(double mean, double cv);
  // True with probability p.
  bool bernoulli(double p);
  // Uniform integer in [0, n).
  int uniform_int(int n);

 private:
  std::mt19937_64 engine_;
};

// SplitMix64 finaliser: a bijective mixing of 64 bits (Steele et al. 2014).
std::uint64_t mix64(std::uint64_t x);

}  // namespace catra
