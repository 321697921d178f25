#include "engine/core/rng.h"

#include <boost/math/distributions/normal.hpp>
#include <cmath>

namespace catra {

std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

Rng::Rng(std::uint64_t seed, std::uint64_t stream, RngComponent component)
    : engine_(mix64(mix64(mix64(seed) ^ stream) ^ static_cast<std::uint64_t>(component))) {}

double Rng::uniform() {
  // 53 random bits, shifted by half a step so the result is in (0, 1).
  const std::uint64_t bits = engine_() >> 11;
  return (static_cast<double>(bits) + 0.5) * 0x1.0p-53;
}

double Rng::normal() {
  static const boost::math::normal_distribution<double> standard;
  return boost::math::quantile(standard, uniform());
}

double Rng::lognormal_mean_cv(double mean, double cv) {
  // For X = exp(mu + s Z): E[X] = exp(mu + s^2/2), CV^2 = exp(s^2) - 1.
  const double s2 = std::log1p(cv * cv);
  const double mu = std::log(mean) - 0.5 * s2;
  return std::exp(mu + std::sqrt(s2) * normal());
}

bool Rng::bernoulli(double p) { return uniform() < p; }

int Rng::uniform_int(int n) {
  int k = static_cast<int>(uniform() * n);
  return k < n ? k : n - 1;
}

}  // namespace catra
