// The control of the probes beside it: a file of a target that links
// catra_observers compiles with the headers observers/ may use, so a probe
// that fails fails for the header it names, not for a broken setup.
#include "engine/base/error.h"
#include "engine/core/rng.h"
#include "engine/optics/prototype.h"
#include "observers/eye.h"

int catra_layering_probe_control() { return 0; }
