// The camera observer (the paper's section 5.1): a camera focused at infinity
// behind the eye's lens, answering every task by measuring the picture it
// takes, not by the closed forms of eye-model.md section 6. The paper checked
// its method this way, with a Point Grey Flea camera behind diffusers; here
// the diffusers are the eye file's lens fields.
//
// For each stimulus it takes what the display showed (the `Presented`): the
// lens position each beam really crosses (the eye's own c and f_e), the
// beam's footprint radius, the luminances as shown, the Landolt C's contrast
// and opening, the PSF model pattern's beta' and sigma'. It traces each beam
// through the lens at fine sampling: a square grid of `samples_across` points
// across the footprint's diameter (about 110 in the disk), each with the
// lens fields at that point (eye-model.md 3, not footprint means), blocked
// outside the pupil (the camera's aperture is the eye's pupil). A collimated
// beam comes to a point on the sensor; each sample sends t of its light
// there and s of it into a Gaussian of its sigma. The camera's own lens
// blurs by a Gaussian of `lens_blur_px`. The sensor (Flea-like defaults)
// collects electrons with Poisson photon noise, adds Gaussian read noise,
// clips at the full well and quantises to `bits` above a black level.
//
// The rules (every constant is a member of CameraParams):
//  - pupil: the ring's counts in the foveal disk (radius
//    foveal_radius_deg) against the same ring's through a clear, unclipped
//    lens (the calibration shot); "seen" when at least `ring_seen_share`.
//  - scan: "faded" when the dot's counts in the foveal disk fall below (1 -
//    fading_threshold) of the calibration shot's (the same beam through a
//    clear, unclipped lens, its expected counts).
//  - brightness: "test brighter" when the test's counts in the foveal disk
//    exceed the reference's (two pictures, each with its own noise).
//  - contrast: the picture of the C (stroke letter_stroke_deg, in a white
//    disk of radius window_radius_deg) is correlated with the four (n)
//    orientations' templates (zero-mean); the best one is the answer.
//  - psf: the test (the single-pixel beam through the cell) and the model
//    pattern (beta' g(sigma') + (1 - beta') point, through a clear lens) are
//    each taken as an HDR pair (a short exposure and one `hdr_ratio` times
//    longer, merged where the long one is not clipped). Each picture's halo
//    share is the share of its counts within fovea_radius_deg that lie
//    beyond core_radius_px, and its halo width the RMS radius of those
//    counts. "Stronger" when the model's halo share exceeds the test's,
//    "wider" when the model's halo width does.
// No lapses, no drift, no Stiles-Crawford effect (a sensor has none):
// what a camera sees of the lens and nothing of a person, so a strategy
// whose likelihood is the standard observer's meets answers its model does
// not describe. Response times are the eye file's (log-normal), so that
// session lengths compare.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include <glm/vec2.hpp>

#include "engine/core/session_parts.h"
#include "engine/optics/prototype.h"
#include "observers/eye.h"

namespace catra {

struct CameraParams {
  // Point Grey Flea2 (FL2-08S2: Sony ICX204, 4.65 um pixels, 12-bit ADC)
  // with an 8 mm lens: 0.0333 deg per pixel.
  double focal_length_mm = 8.0;
  double pixel_pitch_um = 4.65;
  double full_well_e = 16000.0;
  double read_noise_e = 20.0;
  int bits = 12;
  int black_level_dn = 64;
  double lens_blur_px = 1.0;        // the camera lens's own spot, Gaussian SD
  // Exposure: electrons the whole beam of a full-white dot through a clear
  // lens collects; its brightest pixel then holds about 55% of the full well.
  double beam_electrons = 60000.0;
  double hdr_ratio = 64.0;          // psf: the long exposure's length over the short one's
  int samples_across = 12;          // footprint sampling (>= 10 across the diameter)
  // Rules.
  double foveal_radius_deg = 0.25;  // the foveal disk the counts are taken in
  double fading_threshold = 0.3;    // scan: relative loss read as "faded"
  double ring_seen_share = 0.5;     // pupil: share of the calibration counts read as "seen"
  double fovea_radius_deg = 2.5;    // psf: the halo is measured out to here
  double core_radius_px = 3.0;      // psf: the point's core (3 lens-blur SDs)
  double letter_stroke_deg = 0.5;   // the display's default (display/layout, LayoutOptions)
  double window_radius_deg = 2.5;   // the white disk round the C
  int ring_beams = 8;               // pupil: beams in the ring (the layout shows at least 4)

  double deg_per_px() const;
};

// One picture on the sensor: electrons (after noise and quantisation,
// converted back), a square of side 2 radius + 1 centred on the fovea.
struct SensorPicture {
  int radius = 0;
  std::vector<double> e;  // row-major
  double at(int x, int y) const { return e[static_cast<std::size_t>((y + radius) * (2 * radius + 1) + (x + radius))]; }
  // Sum over the pixels whose centres lie within `radius_px` of the centre.
  // A clipped pixel (infinite: its well overflowed, see expose) counts as
  // `clipped_e`: the full well for a picture the camera took, infinity (the
  // sum is then infinite) where no pixel can clip.
  double disk_sum(double radius_px, double clipped_e = std::numeric_limits<double>::infinity()) const;
};

class CameraObserver final : public Observer {
 public:
  CameraObserver(Eye eye, Prototype prototype, std::uint64_t seed, CameraParams params = {});

  Response respond(const Presented& presented, int trial_index) override;
  double session_time_s() const override { return time_s_; }
  int realignments() const override { return 0; }
  Status replay(const Trial& logged) override;

  // What a beam through the lens puts on the sensor, before noise: the
  // light sent straight (t) and the scattered lobes (weight s, sigma in
  // degrees), each a share of the beam's light, for a footprint at nominal
  // position `nominal_mm` of radius `radius_mm`. `clear`: through a clear,
  // unclipped lens (the calibration shot).
  struct Light {
    double direct = 0.0;
    std::vector<std::pair<double, double>> lobes;  // (weight, sigma_deg)
  };
  Light trace(glm::dvec2 nominal_mm, double radius_mm, bool clear) const;
  // The expected electrons of a picture of `light` at luminance `l` (exposure
  // scale `exposure`), radius `radius_px`.
  std::vector<double> expected(const Light& light, double l, double exposure, int radius_px) const;

  const CameraParams& params() const { return p_; }

 private:
  SensorPicture expose(const std::vector<double>& expected_e, int radius_px, class Rng& rng) const;
  SensorPicture hdr(const Light& light, double l, int radius_px, class Rng& rng) const;
  // The contrast rule's orientation templates for `n` orientations: per
  // orientation, 1 for each window pixel (row-major, side 2 window + 1)
  // inside the letter turned that way, and the template's mean over the
  // window. They depend on n and the camera's parameters alone, so they are
  // made once (the hypot per pixel was most of a contrast trial).
  struct LandoltTemplates {
    int n = 0;
    std::vector<std::vector<unsigned char>> inside;
    std::vector<double> mean;
  };
  const LandoltTemplates& landolt_templates(int n);
  LandoltTemplates landolt_;
  Eye eye_;
  Prototype prototype_;
  std::uint64_t seed_;
  CameraParams p_;
  double time_s_ = 0.0;
};

}  // namespace catra
