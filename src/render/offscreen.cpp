// Headless rendering: an OpenGL 3.3 core context from EGL with no window and no display
// (Mesa's surfaceless platform, llvmpipe when there is no GPU), drawing into a multisampled
// framebuffer that is resolved and read back.
#include <drape/error.h>
#include <drape/render.h>

#include <epoxy/egl.h>
#include <epoxy/gl.h>
#include <fmt/format.h>
#include <cfenv>
#include <cstring>

namespace drape {

struct OffscreenRenderer::Context {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  GLuint fbo = 0, color = 0, depth = 0;       // multisampled
  GLuint resolve_fbo = 0, resolve_color = 0;  // single-sampled, read back

  void make_current() const {
    if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context))
      throw Error(ErrorKind::kIo,
                  fmt::format("EGL: cannot make the context current (error {:#x})", eglGetError()));
  }
};

namespace {

// Mesa's shader compiler and rasteriser threads raise floating-point exceptions as a matter of
// course: they run with the exceptions masked, whatever the caller enabled (the threads Mesa
// starts inherit the mask in force when they start), and the caller's state is restored.
class MaskFloatingPointTraps {
 public:
  MaskFloatingPointTraps() { feholdexcept(&saved_); }
  ~MaskFloatingPointTraps() { fesetenv(&saved_); }
  MaskFloatingPointTraps(const MaskFloatingPointTraps&) = delete;
  MaskFloatingPointTraps& operator=(const MaskFloatingPointTraps&) = delete;

 private:
  std::fenv_t saved_;
};

[[noreturn]] void no_context(const std::string& what) {
  throw Error(ErrorKind::kIo,
              fmt::format("headless rendering: {}. It needs EGL with Mesa's surfaceless platform "
                          "(Debian: libegl1 and libegl-mesa0, installed by make)",
                          what));
}

EGLDisplay surfaceless_display() {
  if (!epoxy_has_egl()) no_context("no EGL library could be loaded");
  const char* extensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!extensions || !std::strstr(extensions, "EGL_MESA_platform_surfaceless"))
    no_context("EGL has no surfaceless platform (EGL_MESA_platform_surfaceless)");
  EGLDisplay d =
      eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (d == EGL_NO_DISPLAY) no_context("EGL gave no surfaceless display");
  EGLint major = 0, minor = 0;
  if (!eglInitialize(d, &major, &minor))
    no_context(fmt::format("eglInitialize failed (error {:#x})", eglGetError()));
  return d;
}

}  // namespace

OffscreenRenderer::OffscreenRenderer(int width, int height, int samples)
    : context_(std::make_unique<Context>()), width_(width), height_(height) {
  const MaskFloatingPointTraps masked;
  if (width < 1 || height < 1 || width > 16384 || height > 16384)
    throw Error(ErrorKind::kInput, fmt::format("bad picture size {} x {}", width, height));
  Context& c = *context_;
  c.display = surfaceless_display();
  if (!eglBindAPI(EGL_OPENGL_API)) no_context("EGL cannot bind desktop OpenGL");
  const EGLint attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                               3,
                               EGL_CONTEXT_MINOR_VERSION,
                               3,
                               EGL_CONTEXT_OPENGL_PROFILE_MASK,
                               EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                               EGL_NONE};
  c.context = eglCreateContext(c.display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attributes);
  if (c.context == EGL_NO_CONTEXT)
    no_context(fmt::format("no OpenGL 3.3 core context (EGL error {:#x})", eglGetError()));
  c.make_current();

  GLint max_samples = 1;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  const GLsizei n = std::max(1, std::min(samples, int(max_samples)));
  glGenFramebuffers(1, &c.fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, c.fbo);
  glGenRenderbuffers(1, &c.color);
  glBindRenderbuffer(GL_RENDERBUFFER, c.color);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, n, GL_RGBA8, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, c.color);
  glGenRenderbuffers(1, &c.depth);
  glBindRenderbuffer(GL_RENDERBUFFER, c.depth);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, n, GL_DEPTH_COMPONENT24, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, c.depth);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    no_context(
        fmt::format("a {} x {} framebuffer with {} samples is incomplete", width, height, n));
  glGenFramebuffers(1, &c.resolve_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, c.resolve_fbo);
  glGenRenderbuffers(1, &c.resolve_color);
  glBindRenderbuffer(GL_RENDERBUFFER, c.resolve_color);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, c.resolve_color);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    no_context(fmt::format("a {} x {} framebuffer is incomplete", width, height));
  renderer_ = std::make_unique<Renderer>();
}

OffscreenRenderer::~OffscreenRenderer() {
  const MaskFloatingPointTraps masked;
  Context& c = *context_;
  if (c.context == EGL_NO_CONTEXT) return;
  if (eglMakeCurrent(c.display, EGL_NO_SURFACE, EGL_NO_SURFACE, c.context)) {
    renderer_.reset();
    glDeleteFramebuffers(1, &c.fbo);
    glDeleteFramebuffers(1, &c.resolve_fbo);
    for (GLuint* rb : {&c.color, &c.depth, &c.resolve_color}) glDeleteRenderbuffers(1, rb);
  }
  eglMakeCurrent(c.display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(c.display, c.context);
}

Image OffscreenRenderer::render(const RenderScene& scene, const RenderCamera& camera,
                                const RenderSettings& look, const DrawOptions& options) {
  const MaskFloatingPointTraps masked;
  Context& c = *context_;
  c.make_current();
  glBindFramebuffer(GL_FRAMEBUFFER, c.fbo);
  renderer_->draw(scene, camera, look, options, width_, height_);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, c.fbo);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, c.resolve_fbo);
  glBlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, c.resolve_fbo);
  Image image;
  image.width = width_;
  image.height = height_;
  std::vector<std::uint8_t> rgba(std::size_t(width_) * std::size_t(height_) * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  if (const GLenum e = glGetError(); e != GL_NO_ERROR)
    throw Error(ErrorKind::kIo, fmt::format("OpenGL error {:#x} while rendering", e));
  image.rgb.resize(std::size_t(width_) * std::size_t(height_) * 3);
  for (int y = 0; y < height_; ++y) {  // OpenGL's row 0 is the bottom
    const std::uint8_t* src = rgba.data() + std::size_t(height_ - 1 - y) * std::size_t(width_) * 4;
    std::uint8_t* dst = image.rgb.data() + std::size_t(y) * std::size_t(width_) * 3;
    for (int x = 0; x < width_; ++x)
      for (int k = 0; k < 3; ++k) dst[3 * x + k] = src[4 * x + k];
  }
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  return image;
}

}  // namespace drape
