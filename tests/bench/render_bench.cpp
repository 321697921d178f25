// The renderer's speed (issue 14): a 1920 x 1080 RGB scene with 8 depth
// layers, aim <= 1 s on 2 cores. Apertures from truth maps (the size of a
// session's map set) and from an eye file at 0.02 mm (the reference), glare
// on and off.
#include <cmath>
#include <random>

#include <benchmark/benchmark.h>

#include "engine/optics/prototype.h"
#include "observers/eye.h"
#include "observers/truth_maps.h"
#include "render/view_renderer.h"

namespace catra::render {
namespace {

Scene eight_depths() {
  Scene s;
  s.radiance.width = 1920;
  s.radiance.height = 1080;
  s.radiance.rgb.resize(1920u * 1080u * 3u);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (float& v : s.radiance.rgb) v = u(rng);
  s.depth_m.resize(1920u * 1080u);
  // Eight bands from 0.35 m to infinity: 8 layers for a 2 mm pupil at 60 deg.
  const float depths[8] = {0.35f, 0.45f, 0.6f, 0.8f, 1.2f, 2.0f, 5.0f, INFINITY};
  for (int y = 0; y < 1080; ++y) {
    for (int x = 0; x < 1920; ++x) s.depth_m[static_cast<std::size_t>(y) * 1920 + x] = depths[x / 240];
  }
  return s;
}

void BM_Render1080p8Layers(benchmark::State& state, bool from_maps, bool glare) {
  const Eye eye = default_eye();
  const Aperture ap = from_maps ? aperture_from_maps(truth_maps(eye, *builtin_prototype("phone")), 0.05, "truth")
                                : aperture_from_eye(eye, 0.02);
  const Scene scene = eight_depths();
  RenderOptions o;
  o.fov_deg = 60.0;
  o.glare = glare;
  o.threads = 2;
  RenderInfo info;
  for (auto _ : state) {
    auto v = render_view(scene, ap, o);
    info = v->info;
    benchmark::DoNotOptimize(v->image.rgb.data());
  }
  state.counters["layers"] = static_cast<double>(info.layers.size());
  state.counters["fft_w"] = info.fft_width;
  state.counters["fft_h"] = info.fft_height;
  state.counters["ffts"] = info.forward_ffts + info.inverse_ffts;
}
BENCHMARK_CAPTURE(BM_Render1080p8Layers, maps_glare, true, true)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Render1080p8Layers, maps_no_glare, true, false)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Render1080p8Layers, eye_glare, false, true)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace catra::render

BENCHMARK_MAIN();
