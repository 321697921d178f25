// The display layer's costs per stimulus, on one core: what the direct mode
// adds to every simulated trial (StimulusLayout::shown), laying out the full
// frames, drawing them through OpenGL offscreen and reading them back (EGL,
// Mesa llvmpipe here), and decoding them (the through-display observer).
#include <benchmark/benchmark.h>

#include "display/layout/frame_decoder.h"
#include "display/presenters/offscreen_presenter.h"
#include "display/layout/stimulus_layout.h"
#include "display/layout/stimulus_report.h"

namespace catra {
namespace {

const StimulusLayout& layout_of(const char* name) {
  static const StimulusLayout phone(*builtin_prototype("phone"));
  static const StimulusLayout dlp(*builtin_prototype("dlp_mask"));
  static const StimulusLayout dual(*builtin_prototype("dual_lcd"));
  const std::string n = name;
  return n == "phone" ? phone : n == "dlp_mask" ? dlp : dual;
}

void BM_Shown(benchmark::State& state, const char* prototype, Task task) {
  const StimulusLayout& layout = layout_of(prototype);
  const Stimulus s = example_stimulus(layout.prototype(), task);
  for (auto _ : state) benchmark::DoNotOptimize(layout.shown(s));
}

void BM_Frames(benchmark::State& state, const char* prototype, Task task) {
  const StimulusLayout& layout = layout_of(prototype);
  const Stimulus s = example_stimulus(layout.prototype(), task);
  for (auto _ : state) benchmark::DoNotOptimize(layout.frames(s));
}

void BM_Decode(benchmark::State& state, const char* prototype, Task task) {
  const StimulusLayout& layout = layout_of(prototype);
  const FrameSet f = layout.frames(example_stimulus(layout.prototype(), task));
  for (auto _ : state) benchmark::DoNotOptimize(decode_frames(layout, f));
}

void BM_OffscreenRender(benchmark::State& state, const char* prototype, Task task) {
  const StimulusLayout& layout = layout_of(prototype);
  auto presenter = OffscreenPresenter::create(layout.prototype());
  if (!presenter.ok()) {
    state.SkipWithError(presenter.error().message.c_str());
    return;
  }
  const FrameSet f = layout.frames(example_stimulus(layout.prototype(), task));
  for (auto _ : state) benchmark::DoNotOptimize(presenter.value()->render(f));
}

BENCHMARK_CAPTURE(BM_Shown, phone_pupil, "phone", Task::kPupil);
BENCHMARK_CAPTURE(BM_Shown, phone_scan, "phone", Task::kScan);
BENCHMARK_CAPTURE(BM_Shown, dual_lcd_psf, "dual_lcd", Task::kPsf);
BENCHMARK_CAPTURE(BM_Frames, phone_scan, "phone", Task::kScan);
BENCHMARK_CAPTURE(BM_Frames, dlp_mask_brightness, "dlp_mask", Task::kBrightness);
BENCHMARK_CAPTURE(BM_Frames, dual_lcd_psf, "dual_lcd", Task::kPsf);
BENCHMARK_CAPTURE(BM_Decode, phone_scan, "phone", Task::kScan);
BENCHMARK_CAPTURE(BM_Decode, dlp_mask_brightness, "dlp_mask", Task::kBrightness);
BENCHMARK_CAPTURE(BM_Decode, dual_lcd_psf, "dual_lcd", Task::kPsf);
BENCHMARK_CAPTURE(BM_OffscreenRender, phone_scan, "phone", Task::kScan)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OffscreenRender, dlp_mask_brightness, "dlp_mask", Task::kBrightness)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OffscreenRender, dual_lcd_psf, "dual_lcd", Task::kPsf)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace catra

BENCHMARK_MAIN();
