// The engine from an installed catra: the built-in default eye's truth at
// the lens centre, and the software version.
#include <cstdio>

#include "engine/core/version.h"
#include "observers/eye.h"
#include "observers/lens_field.h"

int main() {
  const catra::Eye eye = catra::default_eye();
  const catra::LensPoint p = catra::lens_at(eye, {0.0, 0.0});
  std::printf("catra %s: default eye t = %.3f s = %.3f at the centre\n", catra::kSoftwareVersion, p.t, p.s);
  return (p.t > 0.0 && p.t <= 1.0) ? 0 : 1;
}
