// Glare: the Fraunhofer diffraction pattern of the eye's aperture (after
// Ritschel et al. 2009, "Temporal glare", the model the CATRA paper's section
// 4 adds to its PSF). The aperture is the pupil disk; its amplitude
// transmission is sqrt(T) of the attenuation map (the cataract's opacities
// diffract), times the lens-fibre grating and the lens particles Ritschel et
// al. describe. Eyelashes, the pupil's flutter and the time course are left
// out: a still image of a steady gaze.
#pragma once

#include <cstdint>
#include <vector>

#include "render/aperture.h"
#include "render/kernel.h"

namespace catra::render {

struct GlareOptions {
  int grid = 2048;                 // FFT grid side, samples
  // Aperture sampling: the pattern reaches +-lambda / (2 dx). Coarser where
  // grid x dx would not hold 1.1 pupil diameters.
  double sample_um = 5.0;
  double reference_nm = 550.0;     // the wavelength the pattern is computed at
  // Lens fibres: a radial grating of `fibre_count` thin lines of relative
  // amplitude loss `fibre_depth`, starting at `fibre_start_mm` from the centre
  // (Ritschel et al.: the lens's radial fibres give the ciliary corona).
  int fibre_count = 180;
  double fibre_depth = 0.05;
  double fibre_start_mm = 0.3;
  // Lens particles: opaque disks of `particle_radius_um`, scattered
  // uniformly over the pupil from a fixed seed (their halo).
  int particle_count = 120;
  double particle_radius_um = 15.0;
  std::uint64_t seed = 20090301;
};

// The pattern at the reference wavelength: intensity on a grid x grid lattice
// of angular step lambda / (grid dx) radians, centred at (grid/2, grid/2),
// windowed to a disk (0.6 to 1.0 of the inscribed circle, raised cosine) and
// normalised to sum 1.
struct GlarePattern {
  int grid = 0;
  double step_rad = 0.0;
  double reference_nm = 0.0;
  std::vector<float> intensity;  // row-major, rows going down the visual field
};
GlarePattern glare_pattern(const Aperture& aperture, const GlareOptions& options);

// The pattern for light of wavelengths `nm` (equal weights) on the render's
// grid: the reference pattern scaled by lambda / lambda_ref in angle (Ritschel
// et al.'s spectral rescaling), each sample binned into the render pixel it
// falls in; unit sum.
Kernel glare_kernel(const GlarePattern& pattern, const std::vector<double>& nm, double deg_per_px);

// The wavelengths of the sRGB primaries' bands used per channel (nm).
std::vector<double> channel_wavelengths_nm(int channel);

// The share of a kernel's light outside its centre pixel.
double spread_share(const Kernel& k);

}  // namespace catra::render
