// How alike two views are, as the paper's Figure 5 compares a rendering with
// a photograph: both shown as 8-bit sRGB (the same exposure), then
//  - PSNR over the three channels, 10 log10(255^2 / MSE), in dB;
//  - SSIM (Wang, Bovik, Sheikh and Simoncelli 2004) of the luma
//    Y' = 0.299 R' + 0.587 G' + 0.114 B' (Rec. 601, on the sRGB codes), with
//    the paper's constants: an 11 x 11 Gaussian window of SD 1.5 px, K1 =
//    0.01, K2 = 0.03, L = 255, the mean over the positions where the window
//    fits in the image.
#pragma once

#include "engine/base/error.h"
#include "render/view_renderer.h"

namespace catra::render {

struct Similarity {
  double psnr_db = 0.0;  // +inf for identical images
  double ssim = 0.0;
};

Result<Similarity> compare_views(const Image& a, const Image& b, double exposure_stops);

}  // namespace catra::render
