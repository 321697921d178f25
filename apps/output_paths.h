// The folders a command's outputs go in: every subcommand makes them as
// needed (`--out NEW/x.json` needs no mkdir first), and only once its input
// is checked, so that bad input leaves no folder behind. A folder that
// cannot be made is a failure to write (exit 1), its message naming the
// option and the path.
#pragma once

#include <string>

#include "engine/base/error.h"

namespace catra {

// Makes the folders the file `path` lies in (nothing when it has none).
// `option` names the path in the message, e.g. "--out".
Status make_parent_folders(const std::string& option, const std::string& path);

// Makes the folder `path` itself and those it lies in (an output folder such
// as `--images DIR`).
Status make_folder(const std::string& option, const std::string& path);

}  // namespace catra
