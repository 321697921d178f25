// Must not compile: planner/ stands alone (engine/base and the maths
// libraries only), so no engine header is on its include path.
#include "engine/core/rng.h"
