// The per-cell measurements of the paper's hierarchy, as small procedures
// behind one interface each, so that a strategy can run them by the paper's
// method of adjustment (`paper`) or as adaptive QUEST+ procedures (`quest`)
// while the hierarchy around them stays the same.
//
// Every procedure is told what was really shown (the Presented's values),
// never what it asked for.
#pragma once

#include <memory>

#include "engine/core/map_set.h"
#include "engine/optics/prototype.h"

namespace catra {

// The pupil: a ring of beams at a lens radius; seen or not.
class PupilMeasure {
 public:
  virtual ~PupilMeasure() = default;
  virtual double ring_radius_mm() const = 0;
  virtual void tell(double shown_radius_mm, bool seen) = 0;
  virtual bool done() const = 0;
  virtual Estimate radius_mm() const = 0;
};

// A brightness match: the log luminance ratio x = ln(L_ref / L_test) at which
// the alternating test and reference look equal.
class MatchMeasure {
 public:
  virtual ~MatchMeasure() = default;
  virtual double log_ratio() const = 0;
  virtual void tell(double shown_log_ratio, bool test_brighter) = 0;
  virtual bool done() const = 0;
  virtual Estimate match_log_ratio() const = 0;
};

// A PSF match: the model pattern's beta and sigma that look like the real
// halo; two answers per trial (stronger? wider?).
class PsfMeasure {
 public:
  virtual ~PsfMeasure() = default;
  virtual double model_beta() const = 0;
  virtual double model_sigma_deg() const = 0;
  virtual void tell(double shown_beta, double shown_sigma_deg, bool model_stronger, bool model_wider) = 0;
  virtual bool done() const = 0;
  virtual Estimate beta() const = 0;
  virtual Estimate sigma_deg() const = 0;
};

// A contrast threshold: the display contrast at which the Landolt C's
// orientation is seen.
class ContrastMeasure {
 public:
  virtual ~ContrastMeasure() = default;
  virtual double contrast() const = 0;
  virtual void tell(double shown_contrast, bool correct) = 0;
  virtual bool done() const = 0;
  virtual Estimate threshold() const = 0;
};

// Makes the procedures of one method.
class MeasurementMethod {
 public:
  virtual ~MeasurementMethod() = default;
  virtual std::unique_ptr<PupilMeasure> pupil() const = 0;
  virtual std::unique_ptr<MatchMeasure> brightness(double min_log_ratio, double max_log_ratio) const = 0;
  // `start_beta`: the paper starts beta from the measured attenuation.
  virtual std::unique_ptr<PsfMeasure> psf(double start_beta) const = 0;
  virtual std::unique_ptr<ContrastMeasure> contrast(int orientations) const = 0;
};

}  // namespace catra
