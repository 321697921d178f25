// The software version written into every session log and maps.json, and
// printed by `catra --version`: `git describe` of the source tree at build
// time (cmake/version.cmake), e.g. "0.1.0-ge1cbab3" or "0.1.0-ge1cbab3-dirty",
// so that logs tell two builds apart; the project version alone outside git.
#pragma once

namespace catra {
extern const char* const kSoftwareVersion;
}  // namespace catra
