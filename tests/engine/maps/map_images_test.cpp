#include "engine/maps/map_images.h"
#include "engine/maps/map_picture.h"

#include <cmath>
#include <cstdlib>
#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <OpenImageIO/imagebuf.h>

#include <gtest/gtest.h>

namespace catra {
namespace {

namespace fs = std::filesystem;

// A fresh folder per test, removed afterwards.
class MapImages : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "catra_map_images_XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::set<std::string> files_in_dir() const {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.insert(e.path().filename().string());
    return names;
  }

  std::string dir_;
};

CellMaps cell(int i, int j, double pitch_mm, double p_opaque) {
  CellMaps c;
  c.cell = {i, j};
  c.xy_mm = {i * pitch_mm, j * pitch_mm};
  c.p_opaque = p_opaque;
  return c;
}

// A 3 x 2 lattice, i in -1..1 and j in 0..1, with (1, 0) missing; attenuation
// on all but (0, 1), a psf only at (0, 0).
MapSet small_map_set() {
  MapSet m;
  m.prototype = "proto-a";
  m.strategy = "paper";
  m.eye = "left";
  m.pitch_mm = 0.5;
  m.pupil_radius_mm = {0.6, 0.05};
  m.cells.push_back(cell(-1, 0, m.pitch_mm, 0.125));
  m.cells.push_back(cell(0, 0, m.pitch_mm, 0.25));
  m.cells.push_back(cell(-1, 1, m.pitch_mm, 0.5));
  m.cells.push_back(cell(0, 1, m.pitch_mm, 0.75));
  m.cells.push_back(cell(1, 1, m.pitch_mm, 1.0));
  for (CellMaps& c : m.cells) {
    if (c.cell == Cell{0, 1}) continue;
    c.attenuation = Estimate{0.1 * (c.cell.i + 2) + 0.01 * c.cell.j, 0.02 + 0.001 * c.cell.i};
  }
  m.cells[1].psf_beta = Estimate{0.3, 0.1};
  m.cells[1].psf_sigma_deg = Estimate{1.7, 0.2};
  return m;
}

struct ReadBack {
  int width = 0;
  int height = 0;
  int nchannels = 0;
  OIIO::TypeDesc format;
  std::vector<float> pixels;  // row-major, first channel only for the EXR tests
  float at(int column, int row) const { return pixels[static_cast<std::size_t>(row * width + column)]; }
};

ReadBack read_image(const std::string& path) {
  OIIO::ImageBuf buf(path);
  ReadBack r;
  if (!buf.read(0, 0, /*force=*/true)) {
    ADD_FAILURE() << path << ": " << buf.geterror();
    return r;
  }
  const OIIO::ImageSpec& spec = buf.spec();
  r.width = spec.width;
  r.height = spec.height;
  r.nchannels = spec.nchannels;
  r.format = spec.format;
  r.pixels.resize(static_cast<std::size_t>(r.width * r.height));
  EXPECT_TRUE(buf.get_pixels(OIIO::ROI(0, r.width, 0, r.height, 0, 1, 0, 1), OIIO::TypeFloat, r.pixels.data()));
  return r;
}

TEST_F(MapImages, ExrHoldsCellValuesWithNanWhereNoCell) {
  const MapSet m = small_map_set();
  std::vector<std::string> written;
  const Status s = write_map_images(m, dir_, &written);
  ASSERT_TRUE(s.ok()) << s.error().message;

  const ReadBack p = read_image(dir_ + "/p_opaque.exr");
  ASSERT_EQ(p.width, 3);
  ASSERT_EQ(p.height, 2);
  EXPECT_EQ(p.nchannels, 1);
  EXPECT_EQ(p.format, OIIO::TypeFloat);
  // Row 0 is j = 1 (+y up), column 0 is i = -1.
  EXPECT_EQ(p.at(0, 0), 0.5f);
  EXPECT_EQ(p.at(1, 0), 0.75f);
  EXPECT_EQ(p.at(2, 0), 1.0f);
  EXPECT_EQ(p.at(0, 1), 0.125f);
  EXPECT_EQ(p.at(1, 1), 0.25f);
  EXPECT_TRUE(std::isnan(p.at(2, 1)));  // (1, 0): no cell

  const ReadBack a = read_image(dir_ + "/attenuation.exr");
  ASSERT_EQ(a.width, 3);
  ASSERT_EQ(a.height, 2);
  EXPECT_EQ(a.at(0, 0), static_cast<float>(0.1 * 1 + 0.01 * 1));
  EXPECT_TRUE(std::isnan(a.at(1, 0)));  // (0, 1): a cell without attenuation
  EXPECT_EQ(a.at(2, 0), static_cast<float>(0.1 * 3 + 0.01 * 1));
  EXPECT_EQ(a.at(0, 1), static_cast<float>(0.1 * 1));
  EXPECT_EQ(a.at(1, 1), static_cast<float>(0.1 * 2));
  EXPECT_TRUE(std::isnan(a.at(2, 1)));

  const ReadBack sd = read_image(dir_ + "/attenuation_sd.exr");
  ASSERT_EQ(sd.width, 3);
  EXPECT_EQ(sd.at(0, 1), static_cast<float>(0.02 - 0.001));
  EXPECT_EQ(sd.at(2, 0), static_cast<float>(0.02 + 0.001));
  EXPECT_TRUE(std::isnan(sd.at(1, 0)));

  // A map that only one cell has still covers the whole lattice.
  const ReadBack beta = read_image(dir_ + "/psf_beta.exr");
  ASSERT_EQ(beta.width, 3);
  ASSERT_EQ(beta.height, 2);
  int finite = 0;
  for (float v : beta.pixels) finite += std::isnan(v) ? 0 : 1;
  EXPECT_EQ(finite, 1);
  EXPECT_EQ(beta.at(1, 1), 0.3f);
  EXPECT_EQ(read_image(dir_ + "/psf_sigma_deg.exr").at(1, 1), 1.7f);
}

TEST_F(MapImages, PngIsRgbOfViewingSize) {
  const MapSet m = small_map_set();
  ASSERT_TRUE(write_map_images(m, dir_, nullptr).ok());
  for (const char* name : {"p_opaque", "attenuation", "psf_beta", "psf_sigma_deg"}) {
    const std::string path = dir_ + "/" + name + ".png";
    ASSERT_TRUE(fs::exists(path)) << path;
    const ReadBack png = read_image(path);
    EXPECT_EQ(png.nchannels, 3) << path;
    // The map area alone is about 450 px wide; a colour bar and margins add to it.
    EXPECT_GE(png.width, 450) << path;
    EXPECT_LE(png.width, 1200) << path;
    EXPECT_GE(png.height, 300) << path;
    EXPECT_LE(png.height, 1000) << path;
  }
  EXPECT_FALSE(fs::exists(dir_ + "/attenuation_sd.png"));
}

TEST_F(MapImages, AbsentMapsWriteNoFile) {
  MapSet m = small_map_set();
  for (CellMaps& c : m.cells) {
    c.attenuation.reset();
    c.psf_beta.reset();
    c.psf_sigma_deg.reset();
  }
  std::vector<std::string> written;
  ASSERT_TRUE(write_map_images(m, dir_, &written).ok());
  const std::set<std::string> expected = {"p_opaque.exr", "p_opaque.png", "overview.png"};
  EXPECT_EQ(files_in_dir(), expected);  // no other map, and no temporary left behind
  ASSERT_EQ(written.size(), 3u);
  for (const std::string& path : written) EXPECT_TRUE(fs::exists(path)) << path;
}

TEST_F(MapImages, ListsEveryFileWritten) {
  const MapSet m = small_map_set();
  std::vector<std::string> written;
  ASSERT_TRUE(write_map_images(m, dir_, &written).ok());
  std::set<std::string> listed;
  for (const std::string& path : written) listed.insert(fs::path(path).filename().string());
  EXPECT_EQ(listed, files_in_dir());
  EXPECT_EQ(listed.size(), written.size());
  EXPECT_EQ(listed.count("contrast_threshold.exr"), 0u);
  // p_opaque, attenuation, psf_beta, psf_sigma_deg pairs, their SDs' EXR
  // (a set without responses is truth: every SD 0, so no SD picture), the overview.
  EXPECT_EQ(listed.size(), 12u);
  EXPECT_EQ(listed.count("psf_beta_sd.exr"), 1u);
  EXPECT_EQ(listed.count("overview.png"), 1u);
}

TEST_F(MapImages, WriteFailureNamesTheFile) {
  const MapSet m = small_map_set();
  std::vector<std::string> written;
  const Status s = write_map_images(m, dir_ + "/no_such_folder", &written);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("p_opaque.exr"), std::string::npos) << s.error().message;
  EXPECT_TRUE(written.empty());
}

TEST_F(MapImages, DuplicateCellIsAnError) {
  MapSet m = small_map_set();
  m.cells.push_back(m.cells.front());
  const Status s = write_map_images(m, dir_, nullptr);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("(-1, 0)"), std::string::npos) << s.error().message;
  EXPECT_TRUE(files_in_dir().empty());
}

// A session's maps (with responses): each estimated map's SD as a picture
// too, and the overview holding every picture.
TEST_F(MapImages, ASessionsSdMapsArePicturesToo) {
  MapSet m = small_map_set();
  m.responses = std::map<std::string, int>{{"total", 10}};
  std::vector<std::string> written;
  ASSERT_TRUE(write_map_images(m, dir_, &written).ok());
  for (const char* name : {"attenuation_sd", "psf_beta_sd", "psf_sigma_deg_sd"}) {
    EXPECT_TRUE(fs::exists(dir_ + "/" + name + ".png")) << name;
    EXPECT_TRUE(fs::exists(dir_ + "/" + name + ".exr")) << name;
  }
  EXPECT_FALSE(fs::exists(dir_ + "/p_opaque_sd.png"));
  const ReadBack single = read_image(dir_ + "/attenuation.png");
  const ReadBack overview = read_image(dir_ + "/overview.png");
  // Two columns (each map beside its SD), four rows (p_opaque alone, then three pairs).
  EXPECT_GE(overview.width, 2 * single.width);
  EXPECT_GE(overview.height, 4 * single.height);
  EXPECT_EQ(written.size(), 15u);  // 7 maps x (PNG + EXR) + the overview
}

// The millimetre axes' ticks (map_picture.h): whole millimetres over a few
// millimetres, half millimetres over less, 2 mm over more than 10 mm.
TEST(MapPicture, TicksAreWholeMillimetresAndZeroIsOne) {
  EXPECT_EQ(millimetre_ticks(-1.5, 1.5), (std::vector<double>{-1.0, 0.0, 1.0}));
  EXPECT_EQ(millimetre_ticks(-2.286, 2.286), (std::vector<double>{-2.0, -1.0, 0.0, 1.0, 2.0}));
  EXPECT_EQ(millimetre_ticks(-0.75, 0.75), (std::vector<double>{-0.5, 0.0, 0.5}));
  EXPECT_EQ(millimetre_ticks(-6.0, 6.0), (std::vector<double>{-6.0, -4.0, -2.0, 0.0, 2.0, 4.0, 6.0}));
  EXPECT_EQ(millimetre_ticks(0.2, 0.4), (std::vector<double>{}));
}

// The note under a map (map_picture.h): the pitch to three significant
// digits, whole numbers without a decimal point.
TEST(MapPicture, TheNoteGivesThePitchToThreeSignificantDigits) {
  EXPECT_EQ(axes_note(0.138062), "lens x, y (mm), +y up; pitch 0.138 mm");  // the quick-start phone's lattice
  EXPECT_EQ(axes_note(0.5), "lens x, y (mm), +y up; pitch 0.5 mm");
  EXPECT_EQ(axes_note(0.4412), "lens x, y (mm), +y up; pitch 0.441 mm");
  EXPECT_EQ(axes_note(1.0), "lens x, y (mm), +y up; pitch 1 mm");
  EXPECT_EQ(axes_note(12.345), "lens x, y (mm), +y up; pitch 12.3 mm");
}

MapSet with_responses(MapSet m) {
  m.responses = std::map<std::string, int>{{"total", 10}};
  return m;
}

TEST_F(MapImages, ComparisonPicturesShowTruthEstimateAndDifference) {
  const MapSet truth = small_map_set();
  MapSet estimate = with_responses(small_map_set());
  for (CellMaps& c : estimate.cells) c.p_opaque = std::min(1.0, c.p_opaque + 0.25);  // over everywhere
  std::vector<std::string> written;
  const Status s = write_comparison_images(estimate, truth, dir_, &written);
  ASSERT_TRUE(s.ok()) << s.error().message;
  for (const char* name : {"p_opaque", "attenuation", "psf_beta", "psf_sigma_deg"}) {
    for (const char* part : {"-truth.png", "-estimate.png", "-difference.png", "-comparison.png"}) {
      EXPECT_TRUE(fs::exists(dir_ + "/" + name + part)) << name << part;
    }
  }
  EXPECT_EQ(written.size(), 16u);
  EXPECT_EQ(written.size(), files_in_dir().size());
  // The p_opaque difference is +0.25 (or less where clipped at 1) in every
  // cell: red of blue-red, above the middle; no cell is blue.
  OIIO::ImageBuf diff(dir_ + "/p_opaque-difference.png");
  ASSERT_TRUE(diff.read(0, 0, true));
  int reddish = 0, bluish = 0;
  for (int y = 0; y < diff.spec().height; ++y) {
    for (int x = 0; x < diff.spec().width; ++x) {
      const float r = diff.getchannel(x, y, 0, 0), g = diff.getchannel(x, y, 0, 1), b = diff.getchannel(x, y, 0, 2);
      if (g > 0.1f) continue;  // white, grey, ink and text
      if (r > b + 0.2f) ++reddish;
      if (b > r + 0.2f) ++bluish;
    }
  }
  EXPECT_GT(reddish, 1000);
  // The colour bar holds the blue half once; the cells add none.
  OIIO::ImageBuf same(dir_ + "/p_opaque-difference.png");
  EXPECT_LT(bluish, reddish);
}

TEST_F(MapImages, ComparisonRefusesMapsOfAnotherLattice) {
  const MapSet truth = small_map_set();
  MapSet estimate = with_responses(small_map_set());
  estimate.pitch_mm = 0.25;
  estimate.prototype = "proto-b";
  const Status s = write_comparison_images(estimate, truth, dir_, nullptr);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("catra truth --prototype proto-b"), std::string::npos) << s.error().message;
  EXPECT_TRUE(files_in_dir().empty());
}

}  // namespace
}  // namespace catra
