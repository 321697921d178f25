// libFuzzer harness (issue 12): the prototype file parser (engine/optics/prototype.cpp).
// Any input must give a value or an Error, never a crash, a hang, a
// sanitizer report or an exception. Seed corpus: corpus/prototype/; inputs
// that once failed: regressions/prototype/ (replayed by the normal test suite).
#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/optics/prototype.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)catra::parse_prototype_toml(text, "fuzz-prototype.toml");
  return 0;
}
