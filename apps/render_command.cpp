// `catra render`: how the measured eye sees a scene (the paper's section 4;
// render/view_renderer.h). Reads a map set (a session's maps.json, or
// `catra truth`'s), or an eye file (through a prototype's truth maps, or
// sampled finely on its own: the reference "photograph"), and a scene
// through OpenImageIO; writes the view as linear EXR and sRGB PNG, the
// render's metadata as JSON, and optionally the input and the view side by side.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>

#include <nlohmann/json.hpp>

#include "apps/commands.h"
#include "engine/maps/maps_json.h"
#include "engine/optics/prototype.h"
#include "observers/eye.h"
#include "observers/truth_maps.h"
#include "render/image_compare.h"
#include "render/scene_io.h"
#include "render/view_renderer.h"

namespace catra {
namespace {

struct RenderArgs {
  std::string maps, eye, prototype, image, depth, out, compare_to;
  double depth_m = 0.0;
  double accommodation_d = 0.0;
  double fov_deg = 40.0;
  double sample_mm = 0.02;
  double rho = 0.05;
  double exposure_stops = 0.0;
  bool glare = true;
  bool side_by_side = false;
  bool quiet = false;
  int threads = 0;
};

nlohmann::ordered_json info_json(const render::RenderInfo& i, const render::Aperture& ap) {
  nlohmann::ordered_json j;
  j["aperture"] = {{"source", ap.source},
                   {"pupil_radius_mm", ap.pupil_radius_mm},
                   {"lattice_mm", ap.lattice_mm},
                   {"stiles_crawford_rho", ap.stiles_crawford_rho},
                   {"sub_apertures", i.sub_apertures},
                   {"apertures", i.apertures},
                   {"transmitted_share", i.transmitted_share},
                   {"scatter_known", i.scatter_known},
                   {"cells_assumed_clear", ap.cells_assumed_clear},
                   {"cells_clipped", ap.cells_clipped}};
  j["deg_per_px"] = i.deg_per_px;
  j["layer_spacing_d"] = i.layer_spacing_d;
  j["spacing_widened"] = i.spacing_widened;
  nlohmann::ordered_json layers = nlohmann::ordered_json::array();
  for (const render::LayerInfo& l : i.layers) {
    layers.push_back({{"defocus_d", l.defocus_d},
                      {"pixels", l.pixels},
                      {"kernel_radius_px", l.kernel_radius_px},
                      {"impulses", l.impulses},
                      {"gaussians", l.gaussians},
                      {"convolved", l.convolved}});
  }
  j["layers"] = layers;
  j["glare"] = i.glare;
  if (i.glare) j["glare_share"] = {i.glare_share[0], i.glare_share[1], i.glare_share[2]};
  j["fft"] = {{"width", i.fft_width}, {"height", i.fft_height}, {"forward", i.forward_ffts}, {"inverse", i.inverse_ffts}};
  j["energy_in"] = {i.energy_in[0], i.energy_in[1], i.energy_in[2]};
  j["energy_out"] = {i.energy_out[0], i.energy_out[1], i.energy_out[2]};
  return j;
}

int run_render(const RenderArgs& a) {
  auto bad = [](const std::string& m) {
    std::cerr << "catra render: " << m << "\n";
    return kExitBadInput;
  };
  // Everything is checked before anything is written.
  if (a.maps.empty() == a.eye.empty()) return bad("give one of --maps FILE or --eye FILE");
  if (!a.maps.empty() && !a.prototype.empty()) return bad("--prototype goes with --eye (a maps.json names its own)");
  if (!a.depth.empty() && a.depth_m != 0.0) return bad("give --depth FILE or --depth-m M, not both");
  if (a.depth_m < 0.0 || !std::isfinite(a.depth_m)) return bad("--depth-m must be > 0 metres");
  if (!(a.fov_deg > 0.0 && a.fov_deg < 180.0)) return bad("--fov-deg must be in (0, 180) (got " + std::to_string(a.fov_deg) + ")");
  if (!(std::abs(a.accommodation_d) <= 20.0)) return bad("--accommodation must be in [-20, 20] diopters");
  if (!(a.sample_mm >= 0.005 && a.sample_mm <= 0.5)) return bad("--sample-mm must be in [0.005, 0.5]");
  if (!(a.rho >= 0.0 && a.rho <= 1.0)) return bad("--stiles-crawford-rho must be in [0, 1] per mm^2");
  if (!(std::abs(a.exposure_stops) <= 30.0)) return bad("--exposure-stops must be in [-30, 30]");

  render::Aperture aperture;
  if (!a.maps.empty()) {
    auto maps = read_maps_file(a.maps);
    if (!maps.ok()) return bad(maps.error().message);
    if (maps->cells.empty()) return bad(a.maps + ": the map set has no cells");
    aperture = render::aperture_from_maps(maps.value(), a.rho, "maps " + a.maps);
  } else {
    auto eye = load_eye_file(a.eye);
    if (!eye.ok()) return bad(eye.error().message);
    if (!a.prototype.empty()) {
      auto proto = load_prototype(a.prototype);
      if (!proto.ok()) return bad(proto.error().message);
      aperture = render::aperture_from_maps(truth_maps(eye.value(), proto.value()), eye->observer.stiles_crawford_rho,
                                            "truth of " + a.eye + " on " + a.prototype);
    } else {
      aperture = render::aperture_from_eye(eye.value(), a.sample_mm);
      aperture.source = "eye " + a.eye + " sampled at " + std::to_string(a.sample_mm) + " mm";
    }
  }
  auto loaded = render::load_scene(a.image, a.depth);
  if (!loaded.ok()) return bad(loaded.error().message);
  render::Scene scene = std::move(loaded->scene);
  if (a.depth_m > 0.0) {
    scene.depth_m.clear();
    scene.uniform_depth_m = a.depth_m;
  }
  std::optional<render::Image> reference;
  if (!a.compare_to.empty()) {
    auto ref = render::load_scene(a.compare_to, "");
    if (!ref.ok()) return bad(ref.error().message);
    if (ref->scene.radiance.width != scene.radiance.width || ref->scene.radiance.height != scene.radiance.height) {
      return bad(a.compare_to + ": the reference is " + std::to_string(ref->scene.radiance.width) + " x " +
                 std::to_string(ref->scene.radiance.height) + ", the scene " + std::to_string(scene.radiance.width) + " x " +
                 std::to_string(scene.radiance.height));
    }
    reference = std::move(ref->scene.radiance);
  }
  std::error_code ec;
  std::filesystem::create_directories(a.out, ec);
  if (ec) {
    std::cerr << "catra render: " << a.out << ": cannot create the folder (" << ec.message() << ")\n";
    return kExitFailure;
  }

  render::RenderOptions o;
  o.fov_deg = a.fov_deg;
  o.accommodation_d = a.accommodation_d;
  o.glare = a.glare;
  o.threads = a.threads;
  const bool bar = !a.quiet && ::isatty(STDERR_FILENO);
  if (bar) {
    o.progress = [](double f, const std::string& what) {
      const int n = static_cast<int>(std::lround(f * 30));
      std::fprintf(stderr, "\rrender [%-30s] %3d%% %-24s", std::string(static_cast<std::size_t>(n), '#').c_str(),
                   static_cast<int>(std::lround(f * 100)), what.c_str());
      std::fflush(stderr);
    };
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto view = render::render_view(scene, aperture, o);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (bar) std::fprintf(stderr, "\r%80s\r", "");
  if (!view.ok()) return bad(view.error().message);
  const render::RenderInfo& info = view->info;

  nlohmann::ordered_json meta;
  meta["schema"] = "catra.render/1";
  meta["image"] = a.image;
  meta["depth"] = a.depth.empty() ? (loaded->depth_from_z ? a.image + " (channel Z)" : "") : a.depth;
  if (scene.depth_m.empty()) meta["depth_m"] = std::isinf(scene.uniform_depth_m) ? -1.0 : scene.uniform_depth_m;
  meta["linear_input"] = loaded->linear_input;
  meta["accommodation_d"] = a.accommodation_d;
  meta["fov_deg"] = a.fov_deg;
  meta["width"] = scene.radiance.width;
  meta["height"] = scene.radiance.height;
  meta["render"] = info_json(info, aperture);
  meta["seconds"] = seconds;
  if (!info.scatter_known) {
    meta["warnings"] = {"scatter unknown: the maps hold attenuation but no PSF, so the light the cataract takes is "
                        "taken from the view and none of it is spread as a halo"};
  }
  std::optional<render::Similarity> similarity;
  if (reference) {
    auto sim = render::compare_views(view->image, *reference, a.exposure_stops);
    if (!sim.ok()) return bad(a.compare_to + ": " + sim.error().message);
    similarity = sim.value();
    meta["compared_to"] = {{"file", a.compare_to},
                           {"exposure_stops", a.exposure_stops},
                           {"psnr_db", std::isinf(similarity->psnr_db) ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(similarity->psnr_db)},
                           {"ssim", similarity->ssim}};
  }
  const std::string exr = (std::filesystem::path(a.out) / "view.exr").string();
  const std::string png = (std::filesystem::path(a.out) / "view.png").string();
  const std::string side = (std::filesystem::path(a.out) / "side-by-side.png").string();
  const std::string json = (std::filesystem::path(a.out) / "render.json").string();
  std::vector<std::pair<std::string, std::string>> attrs = {
      {"catra:aperture", aperture.source},
      {"catra:layers", std::to_string(info.layers.size())},
      {"catra:apertures", std::to_string(info.apertures)},
      {"catra:glare", info.glare ? "on" : "off"},
      {"catra:scatter_known", info.scatter_known ? "yes" : "no"}};
  for (const Status& s : {render::write_view_exr(view->image, attrs, exr), render::write_srgb_png(view->image, a.exposure_stops, png)}) {
    if (!s.ok()) {
      std::cerr << "catra render: " << s.error().message << "\n";
      return kExitFailure;
    }
  }
  if (a.side_by_side) {
    std::vector<const render::Image*> panels = {&scene.radiance};
    if (reference) panels.push_back(&*reference);
    panels.push_back(&view->image);
    if (Status s = render::write_side_by_side_png(panels, a.exposure_stops, side); !s.ok()) {
      std::cerr << "catra render: " << s.error().message << "\n";
      return kExitFailure;
    }
  }
  {
    std::ofstream f(json);
    f << meta.dump(2) << "\n";
    if (!f) {
      std::cerr << "catra render: " << json << ": cannot write\n";
      return kExitFailure;
    }
  }
  if (!a.quiet) {
    std::printf("catra render: %d x %d, %zu depth layer%s, %d sub-apertures in %d aperture%s, lens passes %.1f%% of the light",
                scene.radiance.width, scene.radiance.height, info.layers.size(), info.layers.size() == 1 ? "" : "s",
                info.sub_apertures, info.apertures, info.apertures == 1 ? "" : "s", 100.0 * info.transmitted_share);
    if (info.glare) {
      std::printf(", glare moves %.1f/%.1f/%.1f%% (R/G/B) off the centre pixel", 100 * info.glare_share[0],
                  100 * info.glare_share[1], 100 * info.glare_share[2]);
    }
    std::printf("; %.2f s\n", seconds);
    if (similarity) {
      std::printf("catra render: against %s (sRGB at %+.1f stops): PSNR %.2f dB, SSIM %.4f\n", a.compare_to.c_str(),
                  a.exposure_stops, similarity->psnr_db, similarity->ssim);
    }
    if (!info.scatter_known) std::printf("catra render: warning: scatter unknown (the maps hold no PSF): no halo drawn\n");
    std::printf("catra render: wrote %s, %s%s%s, %s\n", exr.c_str(), png.c_str(), a.side_by_side ? ", " : "",
                a.side_by_side ? side.c_str() : "", json.c_str());
  }
  return kExitOk;
}

}  // namespace

CommandRun add_render_command(CLI::App& app) {
  auto a = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand(
      "render", "Render how the measured eye sees a scene (the CATRA paper's section 4: depth-dependent sub-aperture "
                "PSFs, Eq. 4-6, and glare); writes view.exr (linear), view.png (sRGB) and render.json into --out");
  cmd->add_option("--maps", a->maps, "maps.json of a session, or truth maps (`catra truth`)");
  cmd->add_option("--eye", a->eye, "An eye file instead of maps: sampled finely (--sample-mm), or through --prototype's truth maps");
  cmd->add_option("--prototype", a->prototype, "With --eye: use the eye's truth maps on this prototype (dual_lcd | dlp_mask | phone | FILE)");
  cmd->add_option("--sample-mm", a->sample_mm, "With --eye alone: the lattice the pupil is sampled on, mm")->capture_default_str();
  cmd->add_option("--image", a->image, "The scene: sRGB PNG/JPEG (linearised) or linear EXR radiance (an EXR's Z channel is depth)")
      ->required();
  cmd->add_option("--depth", a->depth, "Depth image in metres (float EXR or TIFF; inf = sky), same size as --image");
  cmd->add_option("--depth-m", a->depth_m, "Every pixel at this distance, metres (default: the Z channel, else infinity)");
  cmd->add_option("--accommodation", a->accommodation_d, "A of Eq. 4: the eye focuses at 1/A metres (diopters)")->capture_default_str();
  cmd->add_option("--fov-deg", a->fov_deg, "Horizontal field of view of the image, degrees")->capture_default_str();
  cmd->add_option("--out", a->out, "Output folder")->required();
  cmd->add_flag("--glare,!--no-glare", a->glare, "Add the aperture's diffraction glare (on by default; its share is printed)");
  cmd->add_flag("--side-by-side", a->side_by_side, "Also write side-by-side.png: the input | the view (| --compare-to's image before the view)");
  cmd->add_option("--compare-to", a->compare_to,
                  "A reference view (e.g. one rendered from the eye file): PSNR and SSIM of this view against it, as 8-bit sRGB at --exposure-stops");
  cmd->add_option("--exposure-stops", a->exposure_stops, "PNG only: scale the linear light by 2^stops before sRGB")->capture_default_str();
  cmd->add_option("--stiles-crawford-rho", a->rho, "With --maps: the Stiles-Crawford coefficient, per mm^2 (a person's own is not measured)")
      ->capture_default_str();
  cmd->add_option("--threads", a->threads, "Worker threads (0: the machine's cores; the view is the same at any count)")->capture_default_str();
  cmd->add_flag("--quiet", a->quiet, "Print nothing on success, no progress bar");
  return [a]() { return run_render(*a); };
}

}  // namespace catra
