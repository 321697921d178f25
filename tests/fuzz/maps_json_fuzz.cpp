// libFuzzer harness (issue 12): the maps.json reader (engine/maps/maps_json.cpp).
// Any input must give a value or an Error, never a crash, a hang, a
// sanitizer report or an exception. Seed corpus: corpus/maps_json/; inputs
// that once failed: regressions/maps_json/ (replayed by the normal test suite).
#include <cstddef>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/maps/maps_json.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  // As read_maps_file does: JSON first (without exceptions), then the schema.
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) return 0;
  (void)catra::maps_from_json(j, "fuzz-maps.json");
  return 0;
}
