// The paper's method of adjustment (section 3): the person adjusts each
// quantity step by step, every step one answer.
#pragma once

#include <memory>

#include "engine/procedures/measurement_method.h"

namespace catra {

std::unique_ptr<MeasurementMethod> adjustment_method();

}  // namespace catra
