// Linear convolution by FFT (FFTW, single precision) on a zero-padded grid,
// and the brute-force convolution the tests check it against.
//
// Plans are made once per grid with FFTW_ESTIMATE (no timing, so the same
// plan and the same bits on every run) and executed with FFTW's new-array
// interface, which may run from several threads at once; the renderer
// spreads independent transforms over its threads, never one transform, so
// a render is bit-identical at any thread count.
#pragma once

#include <complex>
#include <memory>
#include <vector>

#include "render/kernel.h"

namespace catra::render {

// The smallest n' >= n whose prime factors are 2, 3, 5 and 7 (FFTW's fast sizes).
int fft_friendly_size(int n);

class FftGrid {
 public:
  // A grid for images of width x height and kernels of radius up to `kernel_radius`.
  FftGrid(int width, int height, int kernel_radius);
  ~FftGrid();
  FftGrid(const FftGrid&) = delete;
  FftGrid& operator=(const FftGrid&) = delete;

  using Spectrum = std::vector<std::complex<float>>;

  int padded_width() const { return pw_; }
  int padded_height() const { return ph_; }
  std::size_t spectrum_size() const { return static_cast<std::size_t>(ph_) * static_cast<std::size_t>(pw_ / 2 + 1); }

  // The spectrum of an image plane (width x height, row-major), zero-padded.
  Spectrum image_spectrum(const float* plane) const;
  // The spectrum of a kernel, its centre at the grid's origin (wrapped).
  Spectrum kernel_spectrum(const Kernel& k) const;
  // The width x height image of a spectrum (the convolution, cropped).
  std::vector<float> inverse(const Spectrum& spectrum) const;

 private:
  int width_, height_, pw_, ph_;
  struct Plans;
  std::unique_ptr<Plans> plans_;
};

// out(x, y) = sum_k k(dx, dy) in(x - dx, y - dy), zero outside the image.
std::vector<float> convolve_brute_force(const float* plane, int width, int height, const Kernel& k);

}  // namespace catra::render
