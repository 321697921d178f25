#include "display/presenters/gl_renderer.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace catra {
namespace {

// One triangle that covers the viewport: the vertices (-1,-1), (3,-1),
// (-1,3) from gl_VertexID, so no vertex buffer is needed.
constexpr const char* kVertexShader = R"(#version 330 core
void main() {
  vec2 corner = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(corner * 2.0 - 1.0, 0.0, 1.0);
}
)";

// Image row 0 is the top; GL's frame-buffer row 0 is the bottom. The flip
// happens here, once, so a code target holds the layer the right way up for
// GL and the screen pass copies it without flipping again.
constexpr const char* kCopyShader = R"(#version 330 core
uniform usampler2D codes;
uniform ivec2 origin_px;
layout(location = 0) out uint code;
void main() {
  ivec2 size = textureSize(codes, 0);
  ivec2 p = ivec2(gl_FragCoord.xy) - origin_px;
  code = texelFetch(codes, ivec2(p.x, size.y - 1 - p.y), 0).r;
}
)";

constexpr const char* kScreenShader = R"(#version 330 core
uniform usampler2D codes;
uniform ivec2 origin_px;
uniform float max_code;
layout(location = 0) out vec4 level;
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy) - origin_px;
  float v = float(texelFetch(codes, p, 0).r) / max_code;
  level = vec4(v, v, v, 1.0);
}
)";

std::string hex(unsigned value) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%04x", value);
  return text;
}

Status gl_status(const char* what) {
  const GLenum code = glGetError();
  if (code == GL_NO_ERROR) return {};
  // Drain the rest so the next check reports its own error, not this one's.
  while (glGetError() != GL_NO_ERROR) {
  }
  return Error{std::string("OpenGL error ") + hex(code) + " while " + what};
}

Result<GLuint> compile(GLenum kind, const char* source, const char* name) {
  const GLuint shader = glCreateShader(kind);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok == GL_TRUE) return shader;
  GLint length = 0;
  glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
  std::string log(static_cast<std::size_t>(length > 0 ? length : 1), '\0');
  glGetShaderInfoLog(shader, static_cast<GLsizei>(log.size()), nullptr, log.data());
  glDeleteShader(shader);
  return Error{std::string("the ") + name + " shader does not compile: " + log.c_str()};
}

Result<GLuint> link(const char* fragment_source, const char* name) {
  auto vertex = compile(GL_VERTEX_SHADER, kVertexShader, "vertex");
  if (!vertex.ok()) return vertex.error();
  auto fragment = compile(GL_FRAGMENT_SHADER, fragment_source, name);
  if (!fragment.ok()) {
    glDeleteShader(*vertex);
    return fragment.error();
  }
  const GLuint program = glCreateProgram();
  glAttachShader(program, *vertex);
  glAttachShader(program, *fragment);
  glLinkProgram(program);
  glDeleteShader(*vertex);
  glDeleteShader(*fragment);
  GLint ok = GL_FALSE;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (ok == GL_TRUE) return program;
  GLint length = 0;
  glGetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
  std::string log(static_cast<std::size_t>(length > 0 ? length : 1), '\0');
  glGetProgramInfoLog(program, static_cast<GLsizei>(log.size()), nullptr, log.data());
  glDeleteProgram(program);
  return Error{std::string("the ") + name + " program does not link: " + log.c_str()};
}

// Anything that could change a value between the shader and the frame
// buffer is off: blending, dithering, sRGB encoding, and tests that could
// drop fragments.
void exact_pixel_state() {
  glDisable(GL_BLEND);
  glDisable(GL_DITHER);
  glDisable(GL_FRAMEBUFFER_SRGB);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_STENCIL_TEST);
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_MULTISAMPLE);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
}

std::uint16_t max_code(int bit_depth) {
  return static_cast<std::uint16_t>((1u << bit_depth) - 1u);
}

// GL hands rows back bottom first; a LayerImage lists them top first.
template <class Pixel, class ToCode>
LayerImage from_gl_rows(const std::vector<Pixel>& rows, int width_px, int height_px,
                        ToCode to_code) {
  LayerImage image(width_px, height_px);
  for (int gl_row = 0; gl_row < height_px; ++gl_row) {
    const int y = height_px - 1 - gl_row;
    const std::size_t from = static_cast<std::size_t>(gl_row) * static_cast<std::size_t>(width_px);
    for (int x = 0; x < width_px; ++x) image.at(x, y) = to_code(rows[from + static_cast<std::size_t>(x)]);
  }
  return image;
}

}  // namespace

// --- GlCodeTexture ---------------------------------------------------------

GlCodeTexture::GlCodeTexture(GlCodeTexture&& other) noexcept
    : id_(std::exchange(other.id_, 0)),
      width_px_(other.width_px_),
      height_px_(other.height_px_),
      wide_(other.wide_) {}

GlCodeTexture& GlCodeTexture::operator=(GlCodeTexture&& other) noexcept {
  if (this != &other) {
    if (id_ != 0) glDeleteTextures(1, &id_);
    id_ = std::exchange(other.id_, 0);
    width_px_ = other.width_px_;
    height_px_ = other.height_px_;
    wide_ = other.wide_;
  }
  return *this;
}

GlCodeTexture::~GlCodeTexture() {
  if (id_ != 0) glDeleteTextures(1, &id_);
}

Status GlCodeTexture::upload(const LayerImage& image, int bit_depth) {
  if (bit_depth < 1 || bit_depth > 16) {
    return Error{"bit_depth " + std::to_string(bit_depth) + " is outside 1..16"};
  }
  if (image.width_px <= 0 || image.height_px <= 0 ||
      image.codes.size() != static_cast<std::size_t>(image.width_px) * static_cast<std::size_t>(image.height_px)) {
    return Error{"a layer image of " + std::to_string(image.width_px) + " x " +
                 std::to_string(image.height_px) + " px holds " + std::to_string(image.codes.size()) +
                 " codes"};
  }
  const std::uint16_t top = max_code(bit_depth);
  for (std::size_t i = 0; i < image.codes.size(); ++i) {
    if (image.codes[i] > top) {
      const int x = static_cast<int>(i % static_cast<std::size_t>(image.width_px));
      const int y = static_cast<int>(i / static_cast<std::size_t>(image.width_px));
      return Error{"code " + std::to_string(image.codes[i]) + " at pixel (" + std::to_string(x) + ", " +
                   std::to_string(y) + ") is above " + std::to_string(top) + ", the largest of bit depth " +
                   std::to_string(bit_depth)};
    }
  }
  const bool wide = bit_depth > 8;
  const bool same_storage = id_ != 0 && width_px_ == image.width_px && height_px_ == image.height_px &&
                            wide_ == wide;
  if (!same_storage) {
    if (id_ != 0) glDeleteTextures(1, &id_);
    glGenTextures(1, &id_);
    glBindTexture(GL_TEXTURE_2D, id_);
    // Integer textures cannot be filtered; NEAREST also keeps them complete
    // without mipmaps.
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
    glTexImage2D(GL_TEXTURE_2D, 0, wide ? GL_R16UI : GL_R8UI, image.width_px, image.height_px, 0,
                 GL_RED_INTEGER, wide ? GL_UNSIGNED_SHORT : GL_UNSIGNED_BYTE, nullptr);
    width_px_ = image.width_px;
    height_px_ = image.height_px;
    wide_ = wide;
  } else {
    glBindTexture(GL_TEXTURE_2D, id_);
  }
  // Rows are packed tightly (an odd width leaves no 4-byte row alignment).
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
  if (wide) {
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, image.width_px, image.height_px, GL_RED_INTEGER,
                    GL_UNSIGNED_SHORT, image.codes.data());
  } else {
    const std::vector<std::uint8_t> narrow(image.codes.begin(), image.codes.end());
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, image.width_px, image.height_px, GL_RED_INTEGER,
                    GL_UNSIGNED_BYTE, narrow.data());
  }
  return gl_status("uploading a layer image");
}

// --- GlCodeTarget ----------------------------------------------------------

Result<GlCodeTarget> GlCodeTarget::create(int width_px, int height_px) {
  GLint max_size_px = 0;
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size_px);
  if (width_px <= 0 || height_px <= 0 || width_px > max_size_px || height_px > max_size_px) {
    return Error{"a frame buffer of " + std::to_string(width_px) + " x " + std::to_string(height_px) +
                 " px is outside what this GL allows (1 .. " + std::to_string(max_size_px) + " px a side)"};
  }
  GlCodeTarget target;
  target.width_px_ = width_px;
  target.height_px_ = height_px;
  glGenTextures(1, &target.texture_);
  glBindTexture(GL_TEXTURE_2D, target.texture_);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_R16UI, width_px, height_px, 0, GL_RED_INTEGER, GL_UNSIGNED_SHORT,
               nullptr);
  glGenFramebuffers(1, &target.framebuffer_);
  glBindFramebuffer(GL_FRAMEBUFFER, target.framebuffer_);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, target.texture_, 0);
  const GLenum state = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (state != GL_FRAMEBUFFER_COMPLETE) {
    return Error{"a 16-bit integer frame buffer is not usable on this GL (status " + hex(state) + ")"};
  }
  CATRA_TRY(gl_status("making a frame buffer"));
  return target;
}

GlCodeTarget::GlCodeTarget(GlCodeTarget&& other) noexcept
    : framebuffer_(std::exchange(other.framebuffer_, 0)),
      texture_(std::exchange(other.texture_, 0)),
      width_px_(other.width_px_),
      height_px_(other.height_px_) {}

GlCodeTarget& GlCodeTarget::operator=(GlCodeTarget&& other) noexcept {
  if (this != &other) {
    release();
    framebuffer_ = std::exchange(other.framebuffer_, 0);
    texture_ = std::exchange(other.texture_, 0);
    width_px_ = other.width_px_;
    height_px_ = other.height_px_;
  }
  return *this;
}

GlCodeTarget::~GlCodeTarget() { release(); }

void GlCodeTarget::release() {
  if (framebuffer_ != 0) glDeleteFramebuffers(1, &framebuffer_);
  if (texture_ != 0) glDeleteTextures(1, &texture_);
  framebuffer_ = 0;
  texture_ = 0;
}

// --- GlRenderer ------------------------------------------------------------

Result<GlRenderer> GlRenderer::create() {
  GLint major = 0;
  GLint minor = 0;
  glGetIntegerv(GL_MAJOR_VERSION, &major);
  glGetIntegerv(GL_MINOR_VERSION, &minor);
  if (major * 10 + minor < 33) {
    const GLubyte* version = glGetString(GL_VERSION);
    return Error{std::string("OpenGL 3.3 is needed; the context offers ") +
                 (version != nullptr ? reinterpret_cast<const char*>(version) : "no version at all")};
  }
  GlRenderer renderer;
  auto copy = link(kCopyShader, "code copy");
  if (!copy.ok()) return copy.error();
  renderer.copy_program_ = *copy;
  auto screen = link(kScreenShader, "screen");
  if (!screen.ok()) return screen.error();
  renderer.screen_program_ = *screen;
  renderer.copy_origin_location_ = glGetUniformLocation(renderer.copy_program_, "origin_px");
  renderer.screen_origin_location_ = glGetUniformLocation(renderer.screen_program_, "origin_px");
  renderer.screen_max_code_location_ = glGetUniformLocation(renderer.screen_program_, "max_code");
  glGenVertexArrays(1, &renderer.vertex_array_);
  exact_pixel_state();
  CATRA_TRY(gl_status("setting up the renderer"));
  return renderer;
}

GlRenderer::GlRenderer(GlRenderer&& other) noexcept
    : copy_program_(std::exchange(other.copy_program_, 0)),
      screen_program_(std::exchange(other.screen_program_, 0)),
      vertex_array_(std::exchange(other.vertex_array_, 0)),
      screen_max_code_location_(other.screen_max_code_location_),
      copy_origin_location_(other.copy_origin_location_),
      screen_origin_location_(other.screen_origin_location_) {}

GlRenderer& GlRenderer::operator=(GlRenderer&& other) noexcept {
  if (this != &other) {
    release();
    copy_program_ = std::exchange(other.copy_program_, 0);
    screen_program_ = std::exchange(other.screen_program_, 0);
    vertex_array_ = std::exchange(other.vertex_array_, 0);
    screen_max_code_location_ = other.screen_max_code_location_;
    copy_origin_location_ = other.copy_origin_location_;
    screen_origin_location_ = other.screen_origin_location_;
  }
  return *this;
}

GlRenderer::~GlRenderer() { release(); }

void GlRenderer::release() {
  if (copy_program_ != 0) glDeleteProgram(copy_program_);
  if (screen_program_ != 0) glDeleteProgram(screen_program_);
  if (vertex_array_ != 0) glDeleteVertexArrays(1, &vertex_array_);
  copy_program_ = 0;
  screen_program_ = 0;
  vertex_array_ = 0;
}

void GlRenderer::draw_codes(const GlCodeTexture& source, const GlCodeTarget& target) const {
  CATRA_CHECK(source.width_px() == target.width_px() && source.height_px() == target.height_px(),
              "a code copy needs equal sizes");
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, target.framebuffer());
  glViewport(0, 0, target.width_px(), target.height_px());
  glUseProgram(copy_program_);
  glUniform2i(copy_origin_location_, 0, 0);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, source.id());
  glBindVertexArray(vertex_array_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
}

Result<LayerImage> GlRenderer::read_codes(const GlCodeTarget& target) const {
  glBindFramebuffer(GL_READ_FRAMEBUFFER, target.framebuffer());
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glPixelStorei(GL_PACK_ROW_LENGTH, 0);
  std::vector<std::uint16_t> rows(static_cast<std::size_t>(target.width_px()) *
                                  static_cast<std::size_t>(target.height_px()));
  glReadPixels(0, 0, target.width_px(), target.height_px(), GL_RED_INTEGER, GL_UNSIGNED_SHORT,
               rows.data());
  CATRA_TRY(gl_status("reading codes back"));
  return from_gl_rows(rows, target.width_px(), target.height_px(), [](std::uint16_t c) { return c; });
}

void GlRenderer::draw_screen(const GlCodeTarget& source, int bit_depth, const GlViewport& screen,
                             const GlViewport& at) const {
  CATRA_CHECK(at.width_px == source.width_px() && at.height_px == source.height_px(),
              "the screen pass is 1:1");
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
  glDrawBuffer(GL_BACK);
  // Black around the layer where the monitor is larger than its grid.
  glViewport(screen.x_px, screen.y_px, screen.width_px, screen.height_px);
  glClearColor(0.0f, 0.0f, 0.0f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  glViewport(at.x_px, at.y_px, at.width_px, at.height_px);
  glUseProgram(screen_program_);
  glUniform2i(screen_origin_location_, at.x_px, at.y_px);
  glUniform1f(screen_max_code_location_, static_cast<float>(max_code(bit_depth)));
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, source.texture());
  glBindVertexArray(vertex_array_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
}

Result<LayerImage> GlRenderer::read_screen(const GlViewport& at, int bit_depth) const {
  if (bit_depth < 1 || bit_depth > 8) {
    return Error{"an 8-bit screen cannot give back codes of bit depth " + std::to_string(bit_depth)};
  }
  glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  glReadBuffer(GL_BACK);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glPixelStorei(GL_PACK_ROW_LENGTH, 0);
  std::vector<std::uint8_t> rows(static_cast<std::size_t>(at.width_px) * static_cast<std::size_t>(at.height_px));
  glReadPixels(at.x_px, at.y_px, at.width_px, at.height_px, GL_RED, GL_UNSIGNED_BYTE, rows.data());
  CATRA_TRY(gl_status("reading the screen back"));
  // The screen holds round(c * 255 / max) for code c; with max <= 255 the
  // nearest code to level * max / 255 is c again.
  const double codes_per_level = static_cast<double>(max_code(bit_depth)) / 255.0;
  return from_gl_rows(rows, at.width_px, at.height_px, [codes_per_level](std::uint8_t level) {
    return static_cast<std::uint16_t>(std::lround(level * codes_per_level));
  });
}

}  // namespace catra
