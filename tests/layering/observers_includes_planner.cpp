// Must not compile: observers/ may use engine/base, engine/core and
// engine/optics only (docs/architecture.md), so the planner's headers are not
// on its include path. tests/layering/CMakeLists.txt expects the compiler to
// say it cannot find this header.
#include "planner/grid_posterior.h"
