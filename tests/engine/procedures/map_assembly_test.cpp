// The rules the strategies share when they assemble maps
// (engine/procedures/map_assembly.h), against closed forms.
#include "engine/procedures/map_assembly.h"

#include <cmath>
#include <set>

#include <gtest/gtest.h>

namespace catra::map_assembly {
namespace {

TEST(MapAssembly, ContrastThroughAHaloAndBack) {
  // C = C0 / (1 - beta): a halo taking half the light doubles the threshold.
  EXPECT_DOUBLE_EQ(contrast_threshold_through_halo(0.05, 0.5), 0.1);
  EXPECT_DOUBLE_EQ(contrast_threshold_through_halo(0.05, 0.0), 0.05);
  // Capped at full contrast, and a beta of 1 leaves nothing to see.
  EXPECT_DOUBLE_EQ(contrast_threshold_through_halo(0.05, 0.99), 1.0);
  EXPECT_DOUBLE_EQ(contrast_threshold_through_halo(0.05, 1.0), 1.0);
  for (double beta : {0.0, 0.1, 0.37, 0.8, 0.9}) {
    EXPECT_NEAR(beta_from_contrast_threshold(0.05, contrast_threshold_through_halo(0.05, beta)), beta, 1e-12);
  }
  // Below the clear lens's threshold, and above full contrast, clamp to [0, 1].
  EXPECT_DOUBLE_EQ(beta_from_contrast_threshold(0.05, 0.04), 0.0);
  EXPECT_DOUBLE_EQ(beta_from_contrast_threshold(0.05, 1e9), 1.0 - 0.05 / 1e9);
}

TEST(MapAssembly, AHaloIsWiderThanTheFoveaFromFourFifthsOfItsRadius) {
  EXPECT_DOUBLE_EQ(kWideHaloShareOfFovea * kFoveaRadiusDeg, 2.0);
  EXPECT_TRUE(halo_wider_than_fovea(2.0));
  EXPECT_FALSE(halo_wider_than_fovea(1.999));
  EXPECT_EQ(halo_wider_than_fovea_warning(3), "halo wider than the fovea at 3 cells");
  EXPECT_EQ(halo_wider_than_fovea_warning(1, "contrast was measured instead"),
            "halo wider than the fovea at 1 cells: contrast was measured instead");
}

TEST(MapAssembly, LatticeWeightsReproduceABilinearFunction) {
  // f = 1 + 2i - 3j + 0.5ij is bilinear, so interpolating it from the nodes
  // of any lattice square gives it exactly; for negative cells too.
  auto f = [](int i, int j) { return 1.0 + 2.0 * i - 3.0 * j + 0.5 * i * j; };
  for (int stride : {1, 2, 3, 4}) {
    for (int i = -9; i <= 9; ++i) {
      for (int j = -9; j <= 9; ++j) {
        const auto w = lattice_weights(Cell{i, j}, stride, [](Cell) { return true; });
        ASSERT_FALSE(w.empty());
        double sum = 0.0, value = 0.0;
        for (const auto& [node, wt] : w) {
          EXPECT_EQ(((node.i % stride) + stride) % stride, 0);
          EXPECT_EQ(((node.j % stride) + stride) % stride, 0);
          EXPECT_LT(std::abs(node.i - i), stride);  // a corner of the cell's own square
          EXPECT_LT(std::abs(node.j - j), stride);
          sum += wt;
          value += wt * f(node.i, node.j);
        }
        EXPECT_NEAR(sum, 1.0, 1e-12);
        EXPECT_NEAR(value, f(i, j), 1e-9) << "cell " << i << "," << j << " stride " << stride;
      }
    }
  }
  // A node is its own value, weight 1.
  const auto at_node = lattice_weights(Cell{-4, 6}, 2, [](Cell) { return true; });
  ASSERT_EQ(at_node.size(), 1u);
  EXPECT_EQ(at_node[0].first.i, -4);
  EXPECT_EQ(at_node[0].first.j, 6);
  EXPECT_DOUBLE_EQ(at_node[0].second, 1.0);
}

TEST(MapAssembly, MissingCornersAreLeftOutAndTheRestRenormalised) {
  // Cell (1, 1) on stride 4: weights 9/16, 3/16, 3/16, 1/16 on (0,0), (4,0),
  // (0,4), (4,4). Without (0, 0) the other three share the whole.
  const std::set<std::pair<int, int>> nodes{{4, 0}, {0, 4}, {4, 4}};
  auto is_node = [&](Cell c) { return nodes.count({c.i, c.j}) > 0; };
  const auto w = lattice_weights(Cell{1, 1}, 4, is_node);
  ASSERT_EQ(w.size(), 3u);
  EXPECT_NEAR(w[0].second, 3.0 / 7.0, 1e-15);  // (4, 0)
  EXPECT_NEAR(w[1].second, 3.0 / 7.0, 1e-15);  // (0, 4)
  EXPECT_NEAR(w[2].second, 1.0 / 7.0, 1e-15);  // (4, 4)
  // No weighted corner is a node: empty (the caller takes the nearest node).
  EXPECT_TRUE(lattice_weights(Cell{0, 1}, 4, [](Cell c) { return c.i == 4; }).empty());
  EXPECT_TRUE(lattice_weights(Cell{1, 1}, 4, [](Cell) { return false; }).empty());
}

}  // namespace
}  // namespace catra::map_assembly
