// The OpenGL code both presenters share: a layer image goes up as a texture of
// integer codes and comes back down from a frame buffer, pixel for pixel,
// with no filtering, no blending, no colour conversion and no interpolation,
// so that a read-back equals what was sent (tests compare codes exactly).
//
// Two targets:
// - a code target: an off-screen frame buffer holding 16-bit integer codes
//   (GL_R16UI). Drawing into it and reading it back is exact at every bit
//   depth; the offscreen presenter renders only into these.
// - a screen: the bound default frame buffer of a window, 8 bits a channel.
//   A code c of a layer of bit depth b is sent as the level c / (2^b - 1) of
//   full drive, so that the screen shows the layer's own scale; reading the
//   screen back inverts that, exactly when b <= 8 (distinct codes are at least
//   one 8-bit level apart).
//
// GL functions come straight from libglvnd's libOpenGL (GL_GLEXT_PROTOTYPES,
// linked as OpenGL::OpenGL): it dispatches to whichever context is current,
// a GLX one made by GLFW or an EGL one, so no loader is needed. Every call
// here needs a current OpenGL 3.3 core context; the objects belong to it.
#pragma once

#include <cstdint>

#include "display/layout/frames.h"
#include "engine/base/error.h"

namespace catra {

// A rectangle of a frame buffer in GL's own coordinates: x to the right,
// y up from the bottom row.
struct GlViewport {
  int x_px = 0;
  int y_px = 0;
  int width_px = 0;
  int height_px = 0;
};

// A layer image in GPU memory: integer codes (GL_R8UI at bit depths up to 8,
// GL_R16UI above), the image's row 0 in the texture's row 0.
class GlCodeTexture {
 public:
  GlCodeTexture() = default;
  GlCodeTexture(const GlCodeTexture&) = delete;
  GlCodeTexture& operator=(const GlCodeTexture&) = delete;
  GlCodeTexture(GlCodeTexture&& other) noexcept;
  GlCodeTexture& operator=(GlCodeTexture&& other) noexcept;
  ~GlCodeTexture();

  // Uploads `image` (its codes must be below 2^bit_depth, bit_depth 1..16),
  // reusing the GPU storage when the size and format are unchanged.
  Status upload(const LayerImage& image, int bit_depth);

  unsigned id() const { return id_; }
  int width_px() const { return width_px_; }
  int height_px() const { return height_px_; }

 private:
  unsigned id_ = 0;
  int width_px_ = 0;
  int height_px_ = 0;
  bool wide_ = false;  // GL_R16UI rather than GL_R8UI
};

// An off-screen frame buffer of 16-bit integer codes, one layer's grid.
class GlCodeTarget {
 public:
  static Result<GlCodeTarget> create(int width_px, int height_px);
  GlCodeTarget() = default;
  GlCodeTarget(const GlCodeTarget&) = delete;
  GlCodeTarget& operator=(const GlCodeTarget&) = delete;
  GlCodeTarget(GlCodeTarget&& other) noexcept;
  GlCodeTarget& operator=(GlCodeTarget&& other) noexcept;
  ~GlCodeTarget();

  unsigned framebuffer() const { return framebuffer_; }
  unsigned texture() const { return texture_; }
  int width_px() const { return width_px_; }
  int height_px() const { return height_px_; }

 private:
  void release();

  unsigned framebuffer_ = 0;
  unsigned texture_ = 0;
  int width_px_ = 0;
  int height_px_ = 0;
};

// The two shader programs and the (empty) vertex array a core context needs
// to draw one screen-filling triangle.
class GlRenderer {
 public:
  // Fails when the current context is not OpenGL 3.3 or later, or a shader
  // does not build (the message carries the driver's log).
  static Result<GlRenderer> create();
  GlRenderer() = default;
  GlRenderer(const GlRenderer&) = delete;
  GlRenderer& operator=(const GlRenderer&) = delete;
  GlRenderer(GlRenderer&& other) noexcept;
  GlRenderer& operator=(GlRenderer&& other) noexcept;
  ~GlRenderer();

  // Copies the codes of `source` into `target` (same size), exactly.
  void draw_codes(const GlCodeTexture& source, const GlCodeTarget& target) const;
  Result<LayerImage> read_codes(const GlCodeTarget& target) const;

  // Draws `source` as levels of full drive onto the bound default frame
  // buffer's back buffer at `at` (the layer's size), after clearing the whole
  // `screen` to black.
  void draw_screen(const GlCodeTarget& source, int bit_depth, const GlViewport& screen,
                   const GlViewport& at) const;
  // Reads the back buffer at `at` back into codes of `bit_depth` (<= 8).
  Result<LayerImage> read_screen(const GlViewport& at, int bit_depth) const;

 private:
  void release();

  unsigned copy_program_ = 0;    // codes in, codes out (integer output)
  unsigned screen_program_ = 0;  // codes in, levels out (normalised output)
  unsigned vertex_array_ = 0;
  int screen_max_code_location_ = -1;
  int copy_origin_location_ = -1;
  int screen_origin_location_ = -1;
};

}  // namespace catra
