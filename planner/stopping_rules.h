// Stopping rules for a GridPosterior. They are declared in grid_posterior.h
// beside the posterior they read; this header is the place to include for
// them by name.
#pragma once

#include "planner/grid_posterior.h"
