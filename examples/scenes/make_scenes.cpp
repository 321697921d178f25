// Makes the example scenes of `catra render` (examples/scenes/README.md):
//  - night-driving.exr: a road at night in linear radiance, with headlights,
//    tail lights, street lamps and a traffic light at several depths (RGB,
//    half float) and its depth in metres (channel Z, float; inf for the sky);
//  - reading-chart.png: a near-vision reading chart (sRGB), to be viewed at
//    reading distance (--depth-m 0.4).
// Everything is drawn here from geometry and DejaVu Sans (Debian's
// fonts-dejavu-core); nothing is taken from elsewhere. Usage:
//   catra-make-scenes OUT_DIR
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <numbers>
#include <string>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include "render/scene_io.h"

namespace {

using catra::render::Scene;

constexpr const char* kFont = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

// A pinhole camera 1.2 m above a flat road, looking down the road.
struct Camera {
  int width = 960;
  int height = 540;
  double fov_deg = 60.0;
  double height_m = 1.2;
  double f_px() const { return 0.5 * width / std::tan(0.5 * fov_deg * std::numbers::pi / 180.0); }
};

struct Lamp {
  double x_m, y_m, z_m;  // right, up (from the road), ahead
  double radius_m;
  float r, g, b;         // linear radiance
};

Scene night_driving() {
  const Camera cam;
  Scene s;
  s.radiance.width = cam.width;
  s.radiance.height = cam.height;
  s.radiance.rgb.assign(static_cast<std::size_t>(cam.width) * cam.height * 3, 0.0f);
  s.depth_m.assign(static_cast<std::size_t>(cam.width) * cam.height, std::numeric_limits<float>::infinity());
  const double f = cam.f_px();
  const double cx = 0.5 * cam.width, cy = 0.5 * cam.height;
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      const double dx = (x + 0.5 - cx) / f, dy = (cy - y - 0.5) / f;
      float r, g, b;
      float depth = std::numeric_limits<float>::infinity();
      if (dy < -1e-4) {
        // The road: the ray meets the ground at Z = h / -dy.
        const double z = cam.height_m / -dy;
        const double lateral = dx * z;
        depth = static_cast<float>(z * std::sqrt(dx * dx + dy * dy + 1.0));
        // Headlight-lit asphalt falls off with distance.
        const double lit = 0.012 / (1.0 + (z / 25.0) * (z / 25.0));
        r = g = b = static_cast<float>(0.002 + lit);
        if (std::abs(lateral) > 4.0) {
          r = g = b = static_cast<float>(0.0015 + 0.5 * lit);  // verge
          g *= 1.2f;
        }
        const bool centre_dash = std::abs(lateral) < 0.08 && std::fmod(z, 9.0) < 3.0;
        const bool edge_line = std::abs(std::abs(lateral) - 3.6) < 0.08;
        if (centre_dash || edge_line) r = g = b = static_cast<float>(0.01 + 8.0 * lit);
      } else {
        // Night sky, a little brighter near the horizon (town glow).
        const double el = std::atan(dy);
        r = static_cast<float>(0.0008 + 0.004 * std::exp(-el / 0.05));
        g = static_cast<float>(0.0008 + 0.003 * std::exp(-el / 0.05));
        b = static_cast<float>(0.0012 + 0.002 * std::exp(-el / 0.05));
      }
      const std::size_t k = static_cast<std::size_t>(y) * cam.width + x;
      s.radiance.rgb[k * 3 + 0] = r;
      s.radiance.rgb[k * 3 + 1] = g;
      s.radiance.rgb[k * 3 + 2] = b;
      s.depth_m[k] = depth;
    }
  }
  std::vector<Lamp> lamps;
  // Oncoming cars in the left lane: a pair of headlights each.
  for (double z : {18.0, 55.0, 140.0}) {
    for (double side : {-0.75, 0.75}) lamps.push_back({-1.8 + side, 0.65, z, 0.09, 400, 380, 330});
  }
  // A car ahead in our lane: tail lights.
  for (double side : {-0.7, 0.7}) lamps.push_back({1.8 + side, 0.8, 28.0, 0.07, 60, 2, 1});
  // Street lamps on the right, sodium orange.
  for (double z : {12.0, 30.0, 60.0, 120.0}) lamps.push_back({5.5, 7.0, z, 0.25, 150, 85, 25});
  // A traffic light, red, over the road.
  lamps.push_back({3.0, 5.2, 45.0, 0.11, 120, 5, 2});
  for (const Lamp& l : lamps) {
    const double px = cx + f * l.x_m / l.z_m;
    const double py = cy - f * (l.y_m - cam.height_m) / l.z_m;
    const double rad = std::max(0.8, f * l.radius_m / l.z_m);
    const float depth = static_cast<float>(std::sqrt(l.x_m * l.x_m + (l.y_m - cam.height_m) * (l.y_m - cam.height_m) + l.z_m * l.z_m));
    for (int y = static_cast<int>(py - rad - 1); y <= static_cast<int>(py + rad + 1); ++y) {
      for (int x = static_cast<int>(px - rad - 1); x <= static_cast<int>(px + rad + 1); ++x) {
        if (x < 0 || y < 0 || x >= cam.width || y >= cam.height) continue;
        if (std::hypot(x + 0.5 - px, y + 0.5 - py) > rad) continue;
        const std::size_t k = static_cast<std::size_t>(y) * cam.width + x;
        s.radiance.rgb[k * 3 + 0] = l.r;
        s.radiance.rgb[k * 3 + 1] = l.g;
        s.radiance.rgb[k * 3 + 2] = l.b;
        s.depth_m[k] = depth;
      }
    }
  }
  return s;
}

bool reading_chart(const std::string& path) {
  const int w = 1000, h = 700;
  OIIO::ImageSpec spec(w, h, 3, OIIO::TypeFloat);
  OIIO::ImageBuf buf(spec);
  const float paper[3] = {0.92f, 0.91f, 0.88f};
  const float ink[3] = {0.05f, 0.05f, 0.06f};
  OIIO::ImageBufAlgo::fill(buf, paper);
  int y = 60;
  auto line = [&](const std::string& text, int px) {
    y += px + 10;
    return OIIO::ImageBufAlgo::render_text(buf, 40, y, text, px, kFont, ink);
  };
  bool ok = line("catra reading chart", 44);
  ok = ok && line("N24  The quick brown fox", 40);
  ok = ok && line("N18  jumps over the lazy dog and", 30);
  ok = ok && line("N12  reads the small print on the medicine bottle", 20);
  ok = ok && line("N10  Bright lights at night spread into halos and glare", 17);
  ok = ok && line("N8   A cataract scatters light: contrast falls, letters blur, colours fade", 13);
  ok = ok && line("N6   Map the lens, one beam at a time, and see the scene the way the eye does", 10);
  ok = ok && line("N5   0123456789  abcdefghijklmnopqrstuvwxyz  ABCDEFGHIJKLMNOPQRSTUVWXYZ", 9);
  // A row of Landolt C's, gaps up, right, down, left, from 60 px down.
  int x = 60;
  const int cy = 610;
  int k = 0;
  for (int d : {60, 40, 26, 16, 10, 6}) {
    const double ro = 0.5 * d, ri = 0.3 * d, gap = 0.1 * d;
    const int dir = k++ % 4;
    for (int yy = static_cast<int>(cy - ro - 1); yy <= static_cast<int>(cy + ro + 1); ++yy) {
      for (int xx = static_cast<int>(x - ro - 1); xx <= static_cast<int>(x + ro + 1); ++xx) {
        const double u = xx + 0.5 - x, v = yy + 0.5 - cy;
        const double r = std::hypot(u, v);
        if (r > ro || r < ri) continue;
        const bool in_gap = dir == 0 ? (v < 0 && std::abs(u) < gap)
                            : dir == 1 ? (u > 0 && std::abs(v) < gap)
                            : dir == 2 ? (v > 0 && std::abs(u) < gap)
                                       : (u < 0 && std::abs(v) < gap);
        if (!in_gap) buf.setpixel(xx, yy, ink, 3);
      }
    }
    x += d + 60;
  }
  // sRGB out.
  OIIO::ImageBuf out = OIIO::ImageBufAlgo::colorconvert(buf, "linear", "sRGB");
  if (out.has_error()) {
    std::fprintf(stderr, "catra-make-scenes: %s\n", out.geterror().c_str());
    return false;
  }
  return ok && out.write(path, OIIO::TypeUInt8);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2 || std::string(argv[1]) == "--help") {
    std::fprintf(stderr, "usage: catra-make-scenes OUT_DIR\nWrites night-driving.exr and reading-chart.png there.\n");
    return argc == 2 ? 0 : 2;
  }
  std::filesystem::create_directories(argv[1]);
  const std::string dir = argv[1];
  if (auto s = catra::render::write_scene_exr(night_driving(), dir + "/night-driving.exr"); !s.ok()) {
    std::fprintf(stderr, "catra-make-scenes: %s\n", s.error().message.c_str());
    return 1;
  }
  if (!reading_chart(dir + "/reading-chart.png")) {
    std::fprintf(stderr, "catra-make-scenes: cannot write %s/reading-chart.png\n", dir.c_str());
    return 1;
  }
  std::printf("catra-make-scenes: wrote %s/night-driving.exr and %s/reading-chart.png\n", dir.c_str(), dir.c_str());
  return 0;
}
