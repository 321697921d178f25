// libFuzzer harness (issue 12): the study file parser (studies/study_file.cpp).
// Any input must give a value or an Error, never a crash, a hang, a
// sanitizer report or an exception. Seed corpus: corpus/study/; inputs
// that once failed: regressions/study/ (replayed by the normal test suite).
#include <cstddef>
#include <cstdint>
#include <string>

#include "studies/study_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)catra::parse_study_toml(text, "fuzz-study.toml");
  return 0;
}
