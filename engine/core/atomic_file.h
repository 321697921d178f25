// Files that appear whole or not at all (session-output.md, "The command
// line"): write to a temporary name in the same folder, flush it to disk,
// then rename over the target.
#pragma once

#include <functional>
#include <string>

#include "engine/base/error.h"

namespace catra {

// Writes `contents` to `path` atomically.
Status write_file_atomically(const std::string& path, const std::string& contents);
// Calls `write(tmp_path)` to produce the file under a temporary name (for
// writers that take a path, such as image libraries), then renames it into
// place. `write` returns an Error to abandon the file.
Status write_path_atomically(const std::string& path, const std::function<Status(const std::string&)>& write);
// Removes the temporary files a killed writer left in `dir` (".NAME.partial-PID.EXT");
// returns how many. Call it only while holding the folder's lock.
int remove_partial_files(const std::string& dir);

}  // namespace catra
