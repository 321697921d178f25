// An Eye written back as an eye file (eye-model.md 2), so that a changed eye
// (a study's sweep, a cohort member) can be rerun by hand with
// `catra screen --eye`. Reading the text back gives an equal eye.
#pragma once

#include <string>

#include "observers/eye.h"

namespace catra {

// `header` is written as leading comment lines. Image regions keep their
// `file` as written, so the text belongs beside the original eye file.
std::string eye_to_toml(const Eye& eye, const std::string& header = "");

}  // namespace catra
