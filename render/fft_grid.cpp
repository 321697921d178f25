#include "render/fft_grid.h"

#include <cstring>
#include <mutex>

#include <fftw3.h>

namespace catra::render {
namespace {
// FFTW's planner is not thread-safe; its execute functions are.
std::mutex& planner_mutex() {
  static std::mutex m;
  return m;
}

struct FloatBuffer {
  explicit FloatBuffer(std::size_t n) : p(fftwf_alloc_real(n)), size(n) { std::memset(p, 0, n * sizeof(float)); }
  ~FloatBuffer() { fftwf_free(p); }
  FloatBuffer(const FloatBuffer&) = delete;
  FloatBuffer& operator=(const FloatBuffer&) = delete;
  float* p;
  std::size_t size;
};
struct ComplexBuffer {
  explicit ComplexBuffer(std::size_t n) : p(fftwf_alloc_complex(n)), size(n) {}
  ~ComplexBuffer() { fftwf_free(p); }
  ComplexBuffer(const ComplexBuffer&) = delete;
  ComplexBuffer& operator=(const ComplexBuffer&) = delete;
  fftwf_complex* p;
  std::size_t size;
};
}  // namespace

int fft_friendly_size(int n) {
  for (int m = std::max(n, 1);; ++m) {
    int r = m;
    for (int f : {2, 3, 5, 7}) {
      while (r % f == 0) r /= f;
    }
    if (r == 1) return m;
  }
}

struct FftGrid::Plans {
  fftwf_plan forward = nullptr;
  fftwf_plan backward = nullptr;
};

FftGrid::FftGrid(int width, int height, int kernel_radius)
    : width_(width),
      height_(height),
      // Output pixels see kernel offsets in [-r, r] of input pixels inside the
      // image; a period of image + r keeps the wrapped terms out of the crop.
      pw_(fft_friendly_size(width + kernel_radius + 1)),
      ph_(fft_friendly_size(height + kernel_radius + 1)),
      plans_(std::make_unique<Plans>()) {
  std::lock_guard<std::mutex> lock(planner_mutex());
  FloatBuffer real(static_cast<std::size_t>(pw_) * static_cast<std::size_t>(ph_));
  ComplexBuffer spec(spectrum_size());
  plans_->forward = fftwf_plan_dft_r2c_2d(ph_, pw_, real.p, spec.p, FFTW_ESTIMATE);
  plans_->backward = fftwf_plan_dft_c2r_2d(ph_, pw_, spec.p, real.p, FFTW_ESTIMATE);
}

FftGrid::~FftGrid() {
  std::lock_guard<std::mutex> lock(planner_mutex());
  fftwf_destroy_plan(plans_->forward);
  fftwf_destroy_plan(plans_->backward);
}

FftGrid::Spectrum FftGrid::image_spectrum(const float* plane) const {
  FloatBuffer real(static_cast<std::size_t>(pw_) * static_cast<std::size_t>(ph_));
  for (int y = 0; y < height_; ++y) {
    std::memcpy(real.p + static_cast<std::size_t>(y) * pw_, plane + static_cast<std::size_t>(y) * width_,
                static_cast<std::size_t>(width_) * sizeof(float));
  }
  ComplexBuffer spec(spectrum_size());
  fftwf_execute_dft_r2c(plans_->forward, real.p, spec.p);
  Spectrum out(spectrum_size());
  std::memcpy(static_cast<void*>(out.data()), spec.p, spectrum_size() * sizeof(fftwf_complex));
  return out;
}

FftGrid::Spectrum FftGrid::kernel_spectrum(const Kernel& k) const {
  FloatBuffer real(static_cast<std::size_t>(pw_) * static_cast<std::size_t>(ph_));
  for (int dy = -k.radius; dy <= k.radius; ++dy) {
    const int y = (dy + ph_) % ph_;
    for (int dx = -k.radius; dx <= k.radius; ++dx) {
      const int x = (dx + pw_) % pw_;
      real.p[static_cast<std::size_t>(y) * pw_ + x] += k.at(dx, dy);
    }
  }
  ComplexBuffer spec(spectrum_size());
  fftwf_execute_dft_r2c(plans_->forward, real.p, spec.p);
  Spectrum out(spectrum_size());
  std::memcpy(static_cast<void*>(out.data()), spec.p, spectrum_size() * sizeof(fftwf_complex));
  return out;
}

std::vector<float> FftGrid::inverse(const Spectrum& spectrum) const {
  ComplexBuffer spec(spectrum_size());
  std::memcpy(spec.p, spectrum.data(), spectrum_size() * sizeof(fftwf_complex));
  FloatBuffer real(static_cast<std::size_t>(pw_) * static_cast<std::size_t>(ph_));
  fftwf_execute_dft_c2r(plans_->backward, spec.p, real.p);  // destroys spec: it is a copy
  const float scale = 1.0f / (static_cast<float>(pw_) * static_cast<float>(ph_));
  std::vector<float> out(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_));
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      out[static_cast<std::size_t>(y) * width_ + x] = real.p[static_cast<std::size_t>(y) * pw_ + x] * scale;
    }
  }
  return out;
}

std::vector<float> convolve_brute_force(const float* in, int width, int height, const Kernel& k) {
  std::vector<float> out(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0.0f);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      double acc = 0.0;
      for (int dy = -k.radius; dy <= k.radius; ++dy) {
        const int sy = y - dy;
        if (sy < 0 || sy >= height) continue;
        for (int dx = -k.radius; dx <= k.radius; ++dx) {
          const int sx = x - dx;
          if (sx < 0 || sx >= width) continue;
          acc += double(k.at(dx, dy)) * in[static_cast<std::size_t>(sy) * width + sx];
        }
      }
      out[static_cast<std::size_t>(y) * width + x] = static_cast<float>(acc);
    }
  }
  return out;
}

}  // namespace catra::render
