// libFuzzer harness (issue 12): the eye file parser (observers/eye_file.cpp).
// Any input must give a value or an Error, never a crash, a hang, a
// sanitizer report or an exception. Seed corpus: corpus/eye/; inputs
// that once failed: regressions/eye/ (replayed by the normal test suite).
#include <cstddef>
#include <cstdint>
#include <string>

#include "observers/eye.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  // Image opacities are looked up under a folder that does not exist, so an
  // input names files without the harness reading any.
  (void)catra::parse_eye_toml(text, "fuzz-eye.toml", "/nonexistent-catra-fuzz");
  return 0;
}
