// libFuzzer harness (issue 12): the photometer CSV parser of `catra calibrate` (display/calibration/photometer_readings.cpp).
// Any input must give a value or an Error, never a crash, a hang, a
// sanitizer report or an exception. Seed corpus: corpus/photometer_csv/; inputs
// that once failed: regressions/photometer_csv/ (replayed by the normal test suite).
#include <cstddef>
#include <cstdint>
#include <string>

#include "display/calibration/photometer_readings.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)catra::parse_photometer_csv(text, "fuzz.csv", 255, catra::DisplayLayer::kFar);
  (void)catra::parse_photometer_csv(text, "fuzz.csv", 65535, catra::DisplayLayer::kNear);
  return 0;
}
