#include "engine/procedures/map_assembly.h"

#include <algorithm>
#include <cmath>

namespace catra::map_assembly {

bool halo_wider_than_fovea(double sigma_deg) { return sigma_deg >= kWideHaloShareOfFovea * kFoveaRadiusDeg; }

std::string halo_wider_than_fovea_warning(int cells, const std::string& because) {
  std::string text = "halo wider than the fovea at " + std::to_string(cells) + " cells";
  if (!because.empty()) text += ": " + because;
  return text;
}

double contrast_threshold_through_halo(double c0, double beta) {
  return beta < 1.0 ? std::min(1.0, c0 / (1.0 - beta)) : 1.0;
}

double beta_from_contrast_threshold(double c0, double c) { return std::clamp(1.0 - c0 / c, 0.0, 1.0); }

std::vector<std::pair<Cell, double>> lattice_weights(Cell c, int stride, const std::function<bool(Cell)>& is_node) {
  std::vector<std::pair<Cell, double>> w;
  // The square's lower corner: c rounded down to the lattice (also for
  // negative indices).
  const int i0 = static_cast<int>(std::floor(static_cast<double>(c.i) / stride)) * stride;
  const int j0 = static_cast<int>(std::floor(static_cast<double>(c.j) / stride)) * stride;
  const double fx = static_cast<double>(c.i - i0) / stride;
  const double fy = static_cast<double>(c.j - j0) / stride;
  double total = 0.0;
  for (int b = 0; b < 2; ++b) {
    for (int a = 0; a < 2; ++a) {
      // A weight is 0 or at least 1 / stride^2.
      const double wt = (a ? fx : 1.0 - fx) * (b ? fy : 1.0 - fy);
      const Cell corner{i0 + a * stride, j0 + b * stride};
      if (wt > 0.0 && is_node(corner)) {
        w.emplace_back(corner, wt);
        total += wt;
      }
    }
  }
  if (total <= 1e-12) return {};
  for (auto& p : w) p.second /= total;
  return w;
}

}  // namespace catra::map_assembly
