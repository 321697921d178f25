// The software version written into every session log and maps.json.
#pragma once

namespace catra {
inline constexpr const char* kSoftwareVersion = "0.1.0";
}  // namespace catra
