// `catra score` metrics on hand-made map sets (session-output.md, "Scoring"),
// and maps.json round trips.
#include <cmath>

#include <gtest/gtest.h>

#include "engine/maps/maps_json.h"
#include "engine/maps/score.h"
#include "tests/test_support.h"

namespace catra {
namespace {

CellMaps cell(int i, int j, double p, double a, double sd = 0.0) {
  CellMaps c;
  c.cell = Cell{i, j};
  c.xy_mm = glm::dvec2(i, j) * 0.1;
  c.p_opaque = p;
  c.attenuation = Estimate{a, sd};
  return c;
}

MapSet base(double pupil) {
  MapSet m;
  m.pitch_mm = 0.1;
  m.beam_radius_mm = 0.05;
  m.pupil_radius_mm = {pupil, 0.0};
  return m;
}

TEST(Score, MetricsOfTheSpecTable) {
  MapSet truth = base(2.0);
  truth.cells = {cell(0, 0, 1, 0.5), cell(1, 0, 1, 0.3), cell(2, 0, 0, 0.1), cell(3, 0, 0, 0.0)};
  truth.summary.opacity_area_mm2 = 0.02;
  truth.summary.opacity_centroid_mm = glm::dvec2(0.05, 0.0);
  MapSet est = base(2.1);
  // Cell (3, 0) is missing: it counts as clear. Cell (9, 9) is outside the truth: ignored.
  est.cells = {cell(0, 0, 0.9, 0.45, 0.1), cell(1, 0, 0.2, 0.1, 0.05), cell(2, 0, 0.6, 0.3, 0.2), cell(9, 9, 1, 1)};
  est.summary.opacity_area_mm2 = 0.03;
  est.summary.opacity_centroid_mm = glm::dvec2(0.1, 0.0);
  est.responses = std::map<std::string, int>{{"scan", 10}, {"pupil", 3}};
  est.duration_s = 12.5;

  const Score s = score_maps(est, truth);
  EXPECT_NEAR(s.pupil_error_mm, 0.1, 1e-12);
  // E = {(0,0), (2,0)}, T = {(0,0), (1,0)}: Dice = 2 * 1 / 4.
  EXPECT_DOUBLE_EQ(s.opacity_dice, 0.5);
  EXPECT_NEAR(s.area_error_mm2, 0.01, 1e-12);
  EXPECT_NEAR(*s.centroid_error_mm, 0.05, 1e-12);
  EXPECT_NEAR(s.attenuation_mae, (0.05 + 0.2 + 0.2 + 0.0) / 4, 1e-12);
  EXPECT_NEAR(*s.attenuation_mae_opaque, (0.05 + 0.2) / 2, 1e-12);
  // Covered: (0,0) |0.05| <= 0.1645; (1,0) 0.2 > 0.082; (2,0) 0.2 <= 0.329; (3,0) missing, truth 0: covered.
  EXPECT_DOUBLE_EQ(s.attenuation_coverage90, 0.75);
  EXPECT_EQ(*s.responses, 13);
  EXPECT_DOUBLE_EQ(*s.duration_s, 12.5);
  EXPECT_EQ(s.scored_cells, 4);
  EXPECT_FALSE(s.beta_mae_opaque.has_value());
}

TEST(Score, OpacitiesMissedCountsConnectedRegionsWithNoCellFound) {
  MapSet truth = base(2.0);
  MapSet est = base(2.0);
  // Three true opacities: an L of 4 cells (found at one cell), a bar of 3
  // (missed), a pair of 2 (below the 3-cell size: not counted); diagonal
  // neighbours are not connected.
  for (auto [i, j] : {std::pair{0, 0}, {1, 0}, {2, 0}, {2, 1}}) truth.cells.push_back(cell(i, j, 1, 0.5));
  for (auto [i, j] : {std::pair{5, 5}, {5, 6}, {5, 7}}) truth.cells.push_back(cell(i, j, 1, 0.4));
  for (auto [i, j] : {std::pair{8, 0}, {9, 1}, {9, 2}}) truth.cells.push_back(cell(i, j, 1, 0.3));
  truth.cells.push_back(cell(3, 3, 0, 0.0));
  for (const CellMaps& t : truth.cells) est.cells.push_back(cell(t.cell.i, t.cell.j, 0.0, 0.0, 0.01));
  est.cells[2] = cell(2, 0, 0.8, 0.45, 0.1);  // one cell of the L found, its attenuation covered
  const Score s = score_maps(est, truth);
  EXPECT_EQ(s.opacities_true, 2);  // the L and the bar; (8,0) alone and the (9,1)-(9,2) pair are too small
  EXPECT_EQ(s.opacities_missed, 1);
  // Coverage over the 10 truly opaque cells: only the found one holds its truth.
  ASSERT_TRUE(s.attenuation_coverage90_opaque.has_value());
  EXPECT_DOUBLE_EQ(*s.attenuation_coverage90_opaque, 0.1);
  ScoreOptions two;
  two.min_opacity_cells = 2;
  EXPECT_EQ(score_maps(est, truth, two).opacities_true, 3);
  EXPECT_EQ(score_maps(est, truth, two).opacities_missed, 2);
  // No truly opaque cell: no coverage over them.
  EXPECT_FALSE(score_maps(est, base(2.0)).attenuation_coverage90_opaque.has_value());
}

TEST(Score, EmptyOpacitiesAgree) {
  MapSet truth = base(2.0);
  truth.cells = {cell(0, 0, 0, 0.0)};
  MapSet est = base(2.0);
  const Score s = score_maps(est, truth);
  EXPECT_DOUBLE_EQ(s.opacity_dice, 1.0);
  EXPECT_FALSE(s.centroid_error_mm.has_value());
  EXPECT_FALSE(s.attenuation_mae_opaque.has_value());
}

TEST(Score, PsfMetricsSkipHalosWiderThanTheFovea) {
  MapSet truth = base(2.0);
  CellMaps a = cell(0, 0, 1, 0.5), b = cell(1, 0, 1, 0.5);
  a.psf_beta = Estimate{0.5, 0};
  a.psf_sigma_deg = Estimate{1.0, 0};
  a.contrast_threshold = Estimate{0.1, 0};
  b.psf_beta = Estimate{0.5, 0};
  b.psf_sigma_deg = Estimate{3.0, 0};  // beyond the 2.5 degree fovea
  b.contrast_threshold = Estimate{0.1, 0};
  truth.cells = {a, b};
  MapSet est = base(2.0);
  CellMaps ea = a, eb = b;
  ea.psf_beta = Estimate{0.4, 0.1};
  ea.psf_sigma_deg = Estimate{2.0, 0.1};
  ea.contrast_threshold = Estimate{0.12, 0.01};
  eb.psf_beta = Estimate{0.0, 0.1};
  est.cells = {ea, eb};
  const Score s = score_maps(est, truth);
  EXPECT_NEAR(*s.beta_mae_opaque, 0.1, 1e-12);
  EXPECT_NEAR(*s.log_sigma_mae_opaque, std::log(2.0), 1e-12);
  EXPECT_NEAR(*s.contrast_mae_opaque, 0.02, 1e-12);
}

TEST(MapsJson, RoundTripAndSchema) {
  MapSet m = base(1.9);
  m.prototype = "phone";
  m.strategy = "paper";
  m.seed = 7;
  m.eye = "x";
  CellMaps c = cell(1, -2, 0.7, 0.4, 0.05);
  c.psf_beta = Estimate{0.3, 0.02};
  m.cells = {c, cell(0, 0, 0, 0)};
  m.summary.opacity_area_mm2 = 0.01;
  m.summary.opacity_centroid_mm = glm::dvec2(0.1, -0.2);
  m.summary.cataract_decision = true;
  m.summary.cataract_p = 0.97;
  m.summary.cataract_outcome = "present";
  m.stop_reason = "targets met";
  m.summary.warnings = {"w"};
  m.responses = std::map<std::string, int>{{"scan", 5}};
  m.duration_s = 3.5;
  m.planner_ms = PlannerTiming{1, 2, 3};
  m.reliability = Reliability{40, 3, 1.25, 20, 1, 5, 2};
  const std::string dir = test::temp_dir("maps-json");
  ASSERT_TRUE(write_maps_file(m, dir + "/maps.json").ok());
  const nlohmann::json j = nlohmann::json::parse(test::read_text(dir + "/maps.json"));
  EXPECT_EQ(j["schema"], "catra.maps/1");
  EXPECT_EQ(j["responses"]["total"], 5);
  EXPECT_EQ(j["responses"]["brightness"], 0);
  EXPECT_FALSE(j["cells"][1].contains("psf_beta"));  // not measured: no key, not zero
  EXPECT_EQ(j["grid"]["pitch_mm"], 0.1);
  auto back = read_maps_file(dir + "/maps.json");
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->cells.size(), 2u);
  EXPECT_EQ(back->cells[0].cell, (Cell{1, -2}));
  EXPECT_DOUBLE_EQ(back->cells[0].psf_beta->mean, 0.3);
  EXPECT_EQ(back->summary.warnings, m.summary.warnings);
  EXPECT_DOUBLE_EQ(back->summary.opacity_centroid_mm->y, -0.2);
  EXPECT_EQ(j["summary"]["cataract_present"]["outcome"], "present");
  EXPECT_EQ(j["stop_reason"], "targets met");
  EXPECT_EQ(back->summary.cataract_outcome, "present");
  EXPECT_EQ(back->stop_reason, "targets met");
  EXPECT_EQ(j["reliability"]["contradicted"], 3);
  ASSERT_TRUE(back->reliability.has_value());
  EXPECT_EQ(back->reliability->confident, 40);
  EXPECT_DOUBLE_EQ(back->reliability->expected_contradicted, 1.25);
  EXPECT_EQ(back->reliability->scan_false_clear, 2);
  // Bad files are named with the key and the rule.
  test::write_text(dir + "/bad.json", R"({"schema": "catra.maps/1", "pupil_radius_mm": {"mean": 2, "sd": 0},
    "grid": {"pitch_mm": 0.1, "beam_radius_mm": 0.05}, "cells": [{"x_mm": 0, "y_mm": 0, "p_opaque": 2}]})");
  auto bad = read_maps_file(dir + "/bad.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("cells[0].p_opaque"), std::string::npos) << bad.error().message;
}

}  // namespace
}  // namespace catra
