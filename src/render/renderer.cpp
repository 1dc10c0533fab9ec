// The renderer: one OpenGL 3.3 core path. Draw order: opaque (forbidden structures, robot,
// markers, path, targets, arrows) with depth writes, then the translucent cavity walls (far
// faces, then near faces, no depth writes), then the text overlay; into the renderer's own
// framebuffer object (multisampled, resolved), read back as RGBA rows top first.
#include "ctr/render/renderer.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "camera.h"
#include "ctr/anatomy/anatomy.h"
#include "ctr/render/assets.h"
#include "ctr/scene/scene.h"
#include "geometry.h"
#include "gl_api.h"
#include "gl_context.h"
#include "robot_shape.h"
#include "text_atlas.h"

namespace ctr::render {
namespace {

// Colours (RGBA in [0, 1]).
const Eigen::Vector4f kBackground(0.07f, 0.08f, 0.10f, 1.0f);
const Eigen::Vector4f kWall(0.93f, 0.72f, 0.66f, 0.22f);
const Eigen::Vector4f kForbidden(0.78f, 0.24f, 0.22f, 1.0f);
const Eigen::Vector4f kSection[] = {{0.96f, 0.76f, 0.20f, 1.0f},
                                    {0.27f, 0.60f, 0.96f, 1.0f},
                                    {0.55f, 0.85f, 0.45f, 1.0f},
                                    {0.78f, 0.78f, 0.84f, 1.0f}};
const Eigen::Vector4f kUnsafe(1.0f, 0.08f, 0.08f, 1.0f);
const Eigen::Vector4f kTipMarker(1.0f, 1.0f, 1.0f, 1.0f);
const Eigen::Vector4f kSetPoint(0.95f, 0.30f, 0.95f, 1.0f);
const Eigen::Vector4f kPath(0.20f, 0.85f, 0.95f, 1.0f);
const Eigen::Vector4f kTargetPending(0.55f, 0.60f, 0.75f, 1.0f);
const Eigen::Vector4f kTargetCurrent(1.0f, 0.62f, 0.08f, 1.0f);
const Eigen::Vector4f kTargetDone(0.25f, 0.85f, 0.35f, 1.0f);
const Eigen::Vector4f kTextBox(0.0f, 0.0f, 0.0f, 0.55f);
const Eigen::Vector4f kText(0.95f, 0.95f, 0.95f, 1.0f);

constexpr int kTubeSlices = 20;
constexpr double kTargetRadius = 1.0e-3;  // the reach radius of the session (1 mm)
constexpr double kSetPointRadius = 0.6e-3;
constexpr double kPathRadius = 0.25e-3;

struct GpuMesh {
  GLuint vao = 0, vbo = 0, ibo = 0;
  GLsizei count = 0;
};

struct MeshProgram {
  GLuint id = 0;
  GLint model = -1, normal_mat = -1, view_proj = -1, color = -1, eye = -1, lit = -1, specular = -1;
};

struct TextProgram {
  GLuint id = 0;
  GLint viewport = -1, atlas = -1, color = -1;
};

struct AnatomyGpu {
  const anatomy::Anatomy* anatomy = nullptr;
  std::uint64_t hash = 0;
  double cell = -1;
  std::vector<GpuMesh> meshes;
  std::vector<std::vector<Chunk>> chunks;  ///< per mesh: spatial blocks of its index buffer
  std::vector<anatomy::MeshRole> roles;
};

constexpr double kChunkCell = 0.016;  // anatomy blocks culled against the view [m]

}  // namespace

struct Renderer::Impl {
  RendererOptions opt;
  std::unique_ptr<GlContext> ctx;
  GlApi gl;
  std::string info;
  MeshProgram mesh;
  TextProgram text;
  GpuMesh sphere, cylinder, cone, dynamic;
  GLuint text_vao = 0, text_vbo = 0, font_tex = 0;
  TextAtlas atlas;
  AnatomyGpu anatomy;
  // Draw target (multisampled when samples > 0), its single-sample resolve, and the static layer
  // (background, forbidden structures, cavity walls) of a camera that did not move.
  GLuint fbo_draw = 0, rb_color = 0, rb_depth = 0, fbo_resolve = 0, rb_resolve = 0;
  GLuint fbo_cache = 0, rb_cache_color = 0, rb_cache_depth = 0;
  int fb_width = 0, fb_height = 0, samples = 0, max_samples = 0;
  bool cache_valid = false;
  std::optional<CameraPose> last_pose, cache_pose;
  std::unique_ptr<RobotShaper> shaper;
  RobotShape shape;
  MeshData scratch;
  std::vector<float> text_vertices;
  std::vector<std::uint8_t> readback;
  Eigen::Matrix4f view_proj = Eigen::Matrix4f::Identity();
  Eigen::Vector3f eye = Eigen::Vector3f::Zero();

  ~Impl() { release(); }

  void release() {
    if (!ctx || !gl.DeleteBuffers) return;
    ctx->makeCurrent();
    for (GpuMesh* m : {&sphere, &cylinder, &cone, &dynamic}) freeMesh(*m);
    for (GpuMesh& m : anatomy.meshes) freeMesh(m);
    anatomy.meshes.clear();
    freeFramebuffers();
    if (text_vbo) gl.DeleteBuffers(1, &text_vbo);
    if (text_vao) gl.DeleteVertexArrays(1, &text_vao);
    if (font_tex) gl.DeleteTextures(1, &font_tex);
    if (mesh.id) gl.DeleteProgram(mesh.id);
    if (text.id) gl.DeleteProgram(text.id);
  }

  void freeMesh(GpuMesh& m) {
    if (m.vbo) gl.DeleteBuffers(1, &m.vbo);
    if (m.ibo) gl.DeleteBuffers(1, &m.ibo);
    if (m.vao) gl.DeleteVertexArrays(1, &m.vao);
    m = GpuMesh{};
  }

  GLuint compile(GLenum type, const std::string& name) {
    const AssetText a = loadAsset(name);
    const GLuint s = gl.CreateShader(type);
    const char* src = a.text.c_str();
    gl.ShaderSource(s, 1, &src, nullptr);
    gl.CompileShader(s);
    GLint ok = 0;
    gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[2048] = {};
      gl.GetShaderInfoLog(s, sizeof log, nullptr, log);
      gl.DeleteShader(s);
      throw RenderUnavailable(a.origin + ": shader does not compile: " + log);
    }
    return s;
  }

  GLuint link(const std::string& vert, const std::string& frag) {
    const GLuint v = compile(GL_VERTEX_SHADER, vert), f = compile(GL_FRAGMENT_SHADER, frag);
    const GLuint p = gl.CreateProgram();
    gl.AttachShader(p, v);
    gl.AttachShader(p, f);
    gl.LinkProgram(p);
    gl.DeleteShader(v);
    gl.DeleteShader(f);
    GLint ok = 0;
    gl.GetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
      char log[2048] = {};
      gl.GetProgramInfoLog(p, sizeof log, nullptr, log);
      gl.DeleteProgram(p);
      throw RenderUnavailable(vert + " + " + frag + ": program does not link: " + log);
    }
    return p;
  }

  void setupVertexLayout() {
    const auto stride = static_cast<GLsizei>(sizeof(Vertex));
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride,
                           reinterpret_cast<const void*>(offsetof(Vertex, p)));
    gl.EnableVertexAttribArray(1);
    gl.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride,
                           reinterpret_cast<const void*>(offsetof(Vertex, n)));
    gl.EnableVertexAttribArray(2);
    gl.VertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, stride,
                           reinterpret_cast<const void*>(offsetof(Vertex, c)));
  }

  void upload(GpuMesh& m, const MeshData& data, GLenum usage) {
    if (!m.vao) {
      gl.GenVertexArrays(1, &m.vao);
      gl.GenBuffers(1, &m.vbo);
      gl.GenBuffers(1, &m.ibo);
      gl.BindVertexArray(m.vao);
      gl.BindBuffer(GL_ARRAY_BUFFER, m.vbo);
      gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.ibo);
      setupVertexLayout();
    } else {
      gl.BindVertexArray(m.vao);
      gl.BindBuffer(GL_ARRAY_BUFFER, m.vbo);
    }
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(data.vertices.size() * sizeof(Vertex)),
                  data.vertices.data(), usage);
    gl.BufferData(GL_ELEMENT_ARRAY_BUFFER,
                  static_cast<GLsizeiptr>(data.indices.size() * sizeof(std::uint32_t)),
                  data.indices.data(), usage);
    m.count = static_cast<GLsizei>(data.indices.size());
    gl.BindVertexArray(0);
  }

  void init() {
    std::string why;
    if (!ctx) ctx = createOffscreenContext(&why);
    if (!ctx) throw RenderUnavailable(why);
    const std::string missing = loadGl(gl, ctx->getProc());
    if (!missing.empty()) throw RenderUnavailable("GL entry points missing: " + missing);
    const char* version = reinterpret_cast<const char*>(gl.GetString(GL_VERSION));
    const char* renderer = reinterpret_cast<const char*>(gl.GetString(GL_RENDERER));
    info = std::string(renderer ? renderer : "?") + ", OpenGL " + (version ? version : "?");
    int major = 0, minor = 0;
    gl.GetIntegerv(GL_MAJOR_VERSION, &major);
    gl.GetIntegerv(GL_MINOR_VERSION, &minor);
    if (major * 10 + minor < 33) throw RenderUnavailable("OpenGL 3.3 core needed, got " + info);
    gl.GetIntegerv(GL_MAX_SAMPLES, &max_samples);

    mesh.id = link("shaders/mesh.vert", "shaders/mesh.frag");
    mesh.model = gl.GetUniformLocation(mesh.id, "u_model");
    mesh.normal_mat = gl.GetUniformLocation(mesh.id, "u_normal_mat");
    mesh.view_proj = gl.GetUniformLocation(mesh.id, "u_view_proj");
    mesh.color = gl.GetUniformLocation(mesh.id, "u_color");
    mesh.eye = gl.GetUniformLocation(mesh.id, "u_eye_W");
    mesh.lit = gl.GetUniformLocation(mesh.id, "u_lit");
    mesh.specular = gl.GetUniformLocation(mesh.id, "u_specular");
    text.id = link("shaders/text.vert", "shaders/text.frag");
    text.viewport = gl.GetUniformLocation(text.id, "u_viewport");
    text.atlas = gl.GetUniformLocation(text.id, "u_atlas");
    text.color = gl.GetUniformLocation(text.id, "u_color");

    upload(sphere, unitSphere(24, 16), GL_STATIC_DRAW);
    upload(cylinder, unitCylinder(16), GL_STATIC_DRAW);
    upload(cone, unitCone(20), GL_STATIC_DRAW);
    upload(dynamic, MeshData{}, GL_STREAM_DRAW);

    gl.GenVertexArrays(1, &text_vao);
    gl.GenBuffers(1, &text_vbo);
    gl.BindVertexArray(text_vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, text_vbo);
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 4 * sizeof(float), nullptr);
    gl.EnableVertexAttribArray(1);
    gl.VertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, 4 * sizeof(float),
                           reinterpret_cast<const void*>(2 * sizeof(float)));
    gl.BindVertexArray(0);
    gl.GenTextures(1, &font_tex);
    makeFramebuffers();
    if (const GLenum e = gl.GetError(); e != GL_NO_ERROR) {
      throw RenderUnavailable("GL error " + std::to_string(e) + " while setting up the renderer");
    }
  }

  void freeFramebuffers() {
    for (GLuint* f : {&fbo_draw, &fbo_resolve, &fbo_cache}) {
      if (*f) gl.DeleteFramebuffers(1, f);
      *f = 0;
    }
    for (GLuint* r : {&rb_color, &rb_depth, &rb_resolve, &rb_cache_color, &rb_cache_depth}) {
      if (*r) gl.DeleteRenderbuffers(1, r);
      *r = 0;
    }
    cache_valid = false;
  }

  // A framebuffer of colour (RGBA8) and, with depth, depth + stencil, `s` samples (0: none).
  GLuint makeFramebuffer(GLuint* color, GLuint* depth, int s, const char* what) {
    const int w = opt.width, h = opt.height;
    const auto storage = [&](GLuint* rb, GLenum format) {
      gl.GenRenderbuffers(1, rb);
      gl.BindRenderbuffer(GL_RENDERBUFFER, *rb);
      if (s > 0) {
        gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, s, format, w, h);
      } else {
        gl.RenderbufferStorage(GL_RENDERBUFFER, format, w, h);
      }
    };
    GLuint f = 0;
    gl.GenFramebuffers(1, &f);
    gl.BindFramebuffer(GL_FRAMEBUFFER, f);
    storage(color, GL_RGBA8);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, *color);
    if (depth) {
      storage(depth, GL_DEPTH24_STENCIL8);
      gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER,
                                 *depth);
    }
    const GLenum st = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
    if (st != GL_FRAMEBUFFER_COMPLETE) {
      throw RenderUnavailable(std::string(what) + " framebuffer incomplete (" + std::to_string(st) +
                              ") at " + std::to_string(w) + "x" + std::to_string(h));
    }
    return f;
  }

  void makeFramebuffers() {
    freeFramebuffers();
    const int w = opt.width, h = opt.height;
    samples = std::clamp(opt.samples, 0, max_samples);
    fbo_draw = makeFramebuffer(&rb_color, &rb_depth, samples, "draw");
    if (samples > 0) fbo_resolve = makeFramebuffer(&rb_resolve, nullptr, 0, "resolve");
    fb_width = w;
    fb_height = h;
    // The overlay's font follows the picture height (one line ~ 2.5 % of it).
    const double font_scale = std::clamp(0.55 * h / 720.0, 0.35, 1.2);
    atlas = makeTextAtlas(font_scale);
    gl.BindTexture(GL_TEXTURE_2D, font_tex);
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_R8, atlas.width, atlas.height, 0, GL_RED, GL_UNSIGNED_BYTE,
                  atlas.pixels.data());
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  }

  void ensureAnatomy(const anatomy::Anatomy& a) {
    if (anatomy.anatomy == &a && anatomy.hash == a.hash() && anatomy.cell == opt.decimate_cell) {
      return;
    }
    for (GpuMesh& m : anatomy.meshes) freeMesh(m);
    anatomy = AnatomyGpu{};
    cache_valid = false;
    anatomy.anatomy = &a;
    anatomy.hash = a.hash();
    anatomy.cell = opt.decimate_cell;
    for (int i = 0; i < a.numMeshes(); ++i) {
      GpuMesh m;
      MeshData data = anatomyMesh(a.mesh(i), opt.decimate_cell);
      anatomy.chunks.push_back(chunkMesh(data, kChunkCell));
      upload(m, data, GL_STATIC_DRAW);
      anatomy.meshes.push_back(m);
      anatomy.roles.push_back(a.meshRole(i));
    }
  }

  void setColor(const Eigen::Vector4f& c) { gl.Uniform4f(mesh.color, c[0], c[1], c[2], c[3]); }

  void setModel(const Eigen::Affine3f& m) {
    gl.UniformMatrix4fv(mesh.model, 1, GL_FALSE, m.matrix().data());
    const Eigen::Matrix3f n = m.linear().inverse().transpose();
    gl.UniformMatrix3fv(mesh.normal_mat, 1, GL_FALSE, n.data());
  }

  void draw(const GpuMesh& m) {
    gl.BindVertexArray(m.vao);
    gl.DrawElements(GL_TRIANGLES, m.count, GL_UNSIGNED_INT, nullptr);
  }

  // Whether a block can show: not wholly beyond one plane of the view frustum, narrowed to the
  // scissor rectangle (pixels) when there is one. Plane tests in clip space, so that corners
  // behind the eye need no projection.
  bool chunkVisible(const Chunk& c, const Eigen::AlignedBox2f* scissor) const {
    float l = -1, r = 1, b = -1, t = 1;
    if (scissor) {
      l = scissor->min().x() / fb_width * 2 - 1;
      r = scissor->max().x() / fb_width * 2 - 1;
      b = scissor->min().y() / fb_height * 2 - 1;
      t = scissor->max().y() / fb_height * 2 - 1;
    }
    int out[6] = {0, 0, 0, 0, 0, 0};
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3f p = c.box.corner(static_cast<Eigen::AlignedBox3f::CornerType>(k));
      const Eigen::Vector4f h = view_proj * Eigen::Vector4f(p.x(), p.y(), p.z(), 1.0f);
      out[0] += h.x() < l * h.w();
      out[1] += h.x() > r * h.w();
      out[2] += h.y() < b * h.w();
      out[3] += h.y() > t * h.w();
      out[4] += h.z() < -h.w();
      out[5] += h.z() > h.w();
    }
    for (int o : out) {
      if (o == 8) return false;
    }
    return true;
  }

  // Draws the visible blocks of an anatomy mesh, merging neighbours into one call.
  void drawChunked(std::size_t i, const Eigen::AlignedBox2f* scissor) {
    const GpuMesh& m = anatomy.meshes[i];
    gl.BindVertexArray(m.vao);
    std::uint32_t first = 0, count = 0;
    const auto flush = [&] {
      if (count) {
        gl.DrawElements(
            GL_TRIANGLES, static_cast<GLsizei>(count), GL_UNSIGNED_INT,
            reinterpret_cast<const void*>(std::uintptr_t{first} * sizeof(std::uint32_t)));
      }
      count = 0;
    };
    for (const Chunk& c : anatomy.chunks[i]) {
      if (!chunkVisible(c, scissor)) {
        flush();
        continue;
      }
      if (count == 0) first = c.first;
      count += c.count;
    }
    flush();
  }

  void drawSphere(const Eigen::Vector3d& c, double r, const Eigen::Vector4f& rgba) {
    Eigen::Affine3f m = Eigen::Affine3f::Identity();
    m.translate(c.cast<float>());
    m.scale(static_cast<float>(r));
    setModel(m);
    setColor(rgba);
    draw(sphere);
  }

  void drawArrow(const Arrow& a) {
    const double len = a.vector_W.norm();
    if (!(len > 1e-6)) return;
    const Eigen::Vector3d d = a.vector_W / len;
    const Eigen::Matrix3d R =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d).toRotationMatrix();
    const double head = std::min(std::max(0.25 * len, 1.5e-3), len);
    const double shaft = len - head;
    setColor(a.rgba);
    Eigen::Affine3f m = Eigen::Affine3f::Identity();
    m.translate(a.from_W.cast<float>());
    m.rotate(R.cast<float>());
    if (shaft > 0) {
      Eigen::Affine3f s = m;
      s.scale(Eigen::Vector3f(0.3e-3f, 0.3e-3f, static_cast<float>(shaft)));
      setModel(s);
      draw(cylinder);
    }
    Eigen::Affine3f h = m;
    h.translate(Eigen::Vector3f(0, 0, static_cast<float>(shaft)));
    h.scale(Eigen::Vector3f(0.8e-3f, 0.8e-3f, static_cast<float>(head)));
    setModel(h);
    draw(cone);
  }

  // The robot's tubes (and tip marker) into scratch; false when q cannot be drawn.
  bool robotMesh(const Frame& f) {
    const scene::Scene& s = *f.scene;
    if (!s.robot || f.q.size() == 0) return false;
    if (!shaper || &shaper->model() != s.robot.get())
      shaper = std::make_unique<RobotShaper>(*s.robot);
    if (!shaper->compute(s, f.q, shape)) return false;
    const kinematics::RobotModel& model = *s.robot;
    const std::size_t n = shape.tube.size();
    std::vector<TubeSegment> segs(n);
    std::vector<bool> hot(n, f.robot_unstable);
    if (f.robot_colliding && s.anatomy && !f.robot_unstable) {
      bool any = false;
      for (std::size_t k = 0; k < n; ++k) {
        const double r = model.tube(shape.tube[k]).outer_radius;
        const double d = std::min(s.anatomy->signedDistance(shape.p_W[k]),
                                  s.anatomy->signedDistance(shape.p_W[k + 1])) -
                         r;
        hot[k] = d < s.thresholds.d_col;
        any = any || hot[k];
      }
      if (!any) hot.assign(n, true);  // the flag is the caller's measure: show it all
    }
    for (std::size_t k = 0; k < n; ++k) {
      const int tube = shape.tube[k];
      const int sec = std::min(model.sectionOfTube(tube), 3);
      segs[k].a = static_cast<int>(k);
      segs[k].b = static_cast<int>(k + 1);
      segs[k].radius = static_cast<float>(model.tube(tube).outer_radius);
      segs[k].rgba = toRgba8(hot[k] ? kUnsafe : kSection[sec]);
    }
    appendTube(scratch, shape.p_W, segs, kTubeSlices);
    return true;
  }

  void drawText(const std::vector<std::string>& lines) {
    if (lines.empty()) return;
    const float margin = std::max(4.0f, 0.012f * fb_height);
    const float line_h = static_cast<float>(atlas.height);
    float width = 0;
    for (const std::string& l : lines) {
      float w = 0;
      for (char ch : l) {
        const int c = (ch >= 32 && ch < 127) ? ch : '?';
        w += static_cast<float>(atlas.glyphs[static_cast<std::size_t>(c - 32)].advance);
      }
      width = std::max(width, w);
    }
    text_vertices.clear();
    const float aw = static_cast<float>(atlas.width), ah = static_cast<float>(atlas.height);
    const auto quad = [&](float x0, float y0, float x1, float y1, float u0, float v0, float u1,
                          float v1) {
      const float q[6][4] = {{x0, y0, u0, v0}, {x1, y0, u1, v0}, {x1, y1, u1, v1},
                             {x0, y0, u0, v0}, {x1, y1, u1, v1}, {x0, y1, u0, v1}};
      for (const auto& v : q) text_vertices.insert(text_vertices.end(), v, v + 4);
    };
    // Box: the atlas's solid block.
    const float su = (atlas.solid_x + 2.0f) / aw, sv = 2.0f / ah;
    quad(0.5f * margin, 0.5f * margin, 1.5f * margin + width,
         1.5f * margin + line_h * static_cast<float>(lines.size()), su, sv, su, sv);
    const std::size_t box_vertices = text_vertices.size() / 4;
    float y = margin;
    for (const std::string& l : lines) {
      float x = margin;
      for (char ch : l) {
        const int c = (ch >= 32 && ch < 127) ? ch : '?';
        const TextAtlas::Glyph& g = atlas.glyphs[static_cast<std::size_t>(c - 32)];
        const float x0 = x - static_cast<float>(atlas.pad);
        quad(x0, y, x0 + static_cast<float>(g.width), y + line_h, g.x / aw, 0.0f,
             (g.x + g.width) / aw, 1.0f);
        x += static_cast<float>(g.advance);
      }
      y += line_h;
    }
    gl.UseProgram(text.id);
    gl.Uniform2f(text.viewport, static_cast<float>(fb_width), static_cast<float>(fb_height));
    gl.ActiveTexture(GL_TEXTURE0);
    gl.BindTexture(GL_TEXTURE_2D, font_tex);
    gl.Uniform1i(text.atlas, 0);
    gl.BindVertexArray(text_vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, text_vbo);
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(text_vertices.size() * sizeof(float)),
                  text_vertices.data(), GL_STREAM_DRAW);
    gl.Uniform4f(text.color, kTextBox[0], kTextBox[1], kTextBox[2], kTextBox[3]);
    gl.DrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(box_vertices));
    gl.Uniform4f(text.color, kText[0], kText[1], kText[2], kText[3]);
    gl.DrawArrays(GL_TRIANGLES, static_cast<GLint>(box_vertices),
                  static_cast<GLsizei>(text_vertices.size() / 4 - box_vertices));
  }

  static bool samePose(const CameraPose& a, const CameraPose& b) {
    return a.eye_W == b.eye_W && a.target_W == b.target_W && a.up_W == b.up_W &&
           a.fov_y_deg == b.fov_y_deg && a.near_m == b.near_m && a.far_m == b.far_m;
  }

  void beginMeshes() {
    gl.UseProgram(mesh.id);
    gl.UniformMatrix4fv(mesh.view_proj, 1, GL_FALSE, view_proj.data());
    gl.Uniform3f(mesh.eye, eye[0], eye[1], eye[2]);
    gl.Uniform1f(mesh.lit, 1.0f);
  }

  void clearTarget(GLuint target) {
    gl.BindFramebuffer(GL_FRAMEBUFFER, target);
    gl.Viewport(0, 0, fb_width, fb_height);
    gl.ClearColor(kBackground[0], kBackground[1], kBackground[2], kBackground[3]);
    gl.DepthMask(GL_TRUE);
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_LEQUAL);
    gl.Disable(GL_BLEND);
    gl.Disable(GL_CULL_FACE);
    gl.Disable(GL_STENCIL_TEST);
    gl.Disable(GL_SCISSOR_TEST);
  }

  // Opaque forbidden structures (static).
  void drawForbidden() {
    gl.Uniform1f(mesh.specular, 0.25f);
    setModel(Eigen::Affine3f::Identity());
    setColor(kForbidden);
    for (std::size_t i = 0; i < anatomy.meshes.size(); ++i) {
      if (anatomy.roles[i] == anatomy::MeshRole::kForbiddenStructure) drawChunked(i, nullptr);
    }
  }

  // Translucent cavity walls: far faces, then near faces, over the opaque depth (no writes).
  // scissor: only the blocks that reach into it (pixels).
  void drawWalls(const Eigen::AlignedBox2f* scissor = nullptr) {
    gl.Enable(GL_BLEND);
    gl.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    gl.DepthMask(GL_FALSE);
    gl.Enable(GL_CULL_FACE);
    gl.Uniform1f(mesh.specular, 0.12f);
    setModel(Eigen::Affine3f::Identity());
    setColor(kWall);
    for (GLenum cull : {GL_FRONT, GL_BACK}) {
      gl.CullFace(cull);
      for (std::size_t i = 0; i < anatomy.meshes.size(); ++i) {
        if (anatomy.roles[i] == anatomy::MeshRole::kCavityWall) drawChunked(i, scissor);
      }
    }
    gl.Disable(GL_CULL_FACE);
    gl.DepthMask(GL_TRUE);
    gl.Disable(GL_BLEND);
  }

  // Everything that moves (opaque): robot and path (streamed), tip, set-point, targets, arrows.
  // Adds the screen-space bounds of what it draws to *boxes (pixels, GL's bottom-left origin):
  // one box per object or per few tube segments.
  void drawDynamic(const Frame& f, bool robot, std::vector<Eigen::AlignedBox2f>* boxes) {
    const scene::Scene& s = *f.scene;
    gl.Uniform1f(mesh.specular, 0.25f);
    Eigen::AlignedBox2f box;
    const auto extend = [&](const Eigen::Vector3d& p, double r) {
      for (int c = 0; c < (r > 0 ? 8 : 1); ++c) {
        const Eigen::Vector3d q =
            p + r * Eigen::Vector3d(c & 1 ? 1 : -1, c & 2 ? 1 : -1, c & 4 ? 1 : -1);
        const Eigen::Vector4f h =
            view_proj * Eigen::Vector4f(static_cast<float>(q.x()), static_cast<float>(q.y()),
                                        static_cast<float>(q.z()), 1.0f);
        if (h.w() <= 1e-6f) {  // behind the eye: no useful bound
          box.extend(Eigen::Vector2f(-1e9f, -1e9f));
          box.extend(Eigen::Vector2f(1e9f, 1e9f));
          return;
        }
        box.extend(Eigen::Vector2f((h.x() / h.w() * 0.5f + 0.5f) * fb_width,
                                   (h.y() / h.w() * 0.5f + 0.5f) * fb_height));
      }
    };
    const auto close = [&] {
      if (!box.isEmpty()) boxes->push_back(box);
      box.setEmpty();
    };
    if (!scratch.indices.empty()) {
      upload(dynamic, scratch, GL_STREAM_DRAW);
      setModel(Eigen::Affine3f::Identity());
      setColor(Eigen::Vector4f::Ones());
      draw(dynamic);
      constexpr std::size_t kGroup = 6 * kTubeSlices;  // about three tube segments
      for (std::size_t i = 0; i < scratch.vertices.size(); ++i) {
        const Vertex& v = scratch.vertices[i];
        extend(Eigen::Vector3d(v.p[0], v.p[1], v.p[2]), 0);
        if (i % kGroup == kGroup - 1) close();
      }
      close();
    }
    if (robot) {
      const double r_tip = s.robot->tube(0).outer_radius * 1.35;
      drawSphere(shape.tip_W, r_tip, f.robot_unstable ? kUnsafe : kTipMarker);
      extend(shape.tip_W, r_tip);
      close();
    }
    if (f.set_point_W) {
      drawSphere(*f.set_point_W, kSetPointRadius, kSetPoint);
      extend(*f.set_point_W, kSetPointRadius);
      close();
    }
    for (std::size_t i = 0; i < s.targets_W.size(); ++i) {
      const TargetState st = i < f.targets.size() ? f.targets[i] : TargetState::kPending;
      const Eigen::Vector4f& c = st == TargetState::kDone      ? kTargetDone
                                 : st == TargetState::kCurrent ? kTargetCurrent
                                                               : kTargetPending;
      drawSphere(s.targets_W[i], kTargetRadius, c);
      extend(s.targets_W[i], kTargetRadius);
      close();
    }
    for (const Arrow& a : f.arrows) {
      drawArrow(a);
      extend(a.from_W, 1e-3);
      extend(a.from_W + a.vector_W, 1e-3);
      close();
    }
  }

  // Integer pixel rectangles covering the boxes, padded, clipped to the picture and merged until
  // no two overlap (a pixel in two would get the walls twice).
  std::vector<Eigen::AlignedBox2i> disjointRects(
      const std::vector<Eigen::AlignedBox2f>& boxes) const {
    const Eigen::AlignedBox2i screen(Eigen::Vector2i(0, 0), Eigen::Vector2i(fb_width, fb_height));
    std::vector<Eigen::AlignedBox2i> r;
    for (const Eigen::AlignedBox2f& b : boxes) {
      Eigen::AlignedBox2i q(
          Eigen::Vector2i(static_cast<int>(std::floor(std::max(b.min().x(), -1e6f))) - 2,
                          static_cast<int>(std::floor(std::max(b.min().y(), -1e6f))) - 2),
          Eigen::Vector2i(static_cast<int>(std::ceil(std::min(b.max().x(), 1e6f))) + 2,
                          static_cast<int>(std::ceil(std::min(b.max().y(), 1e6f))) + 2));
      q = q.intersection(screen);
      if (!q.isEmpty() && q.sizes().minCoeff() > 0) r.push_back(q);
    }
    for (bool merged = true; merged;) {
      merged = false;
      for (std::size_t i = 0; i < r.size() && !merged; ++i) {
        for (std::size_t j = i + 1; j < r.size() && !merged; ++j) {
          const Eigen::AlignedBox2i x = r[i].intersection(r[j]);
          if (!x.isEmpty() && x.sizes().minCoeff() > 0) {  // overlapping (not just touching)
            r[i].extend(r[j]);
            r.erase(r.begin() + static_cast<std::ptrdiff_t>(j));
            merged = true;
          }
        }
      }
    }
    return r;
  }

  void buildCache(const CameraPose& pose) {
    if (!fbo_cache) fbo_cache = makeFramebuffer(&rb_cache_color, &rb_cache_depth, samples, "cache");
    clearTarget(fbo_cache);
    beginMeshes();
    drawForbidden();
    drawWalls();
    cache_pose = pose;
    cache_valid = true;
  }

  void drawFrame(const Frame& f) {
    if (!f.scene) throw std::invalid_argument("render::Frame: no scene");
    const scene::Scene& s = *f.scene;
    if (s.anatomy) ensureAnatomy(*s.anatomy);

    // The robot and path first: the tip camera needs the tip.
    scratch.clear();
    const bool robot = robotMesh(f);
    if (f.path_W.size() >= 2) {
      std::vector<TubeSegment> segs(f.path_W.size() - 1);
      for (std::size_t k = 0; k < segs.size(); ++k) {
        segs[k].a = static_cast<int>(k);
        segs[k].b = static_cast<int>(k + 1);
        segs[k].radius = static_cast<float>(kPathRadius);
        segs[k].rgba = toRgba8(kPath);
      }
      appendTube(scratch, f.path_W, segs, 8);
    }
    const CameraPose cam =
        f.camera_pose ? *f.camera_pose
                      : detail::cameraFromTip(f.camera, s, robot, shape.tip_W, shape.tangent_W);
    const double aspect = static_cast<double>(fb_width) / fb_height;
    view_proj = projectionMatrix(cam, aspect) * viewMatrix(cam);
    eye = cam.eye_W.cast<float>();

    // A camera that stays where it was (overview, endoscope) draws the static layer once and
    // then, per frame, only what moves plus the walls in front of it (stencil): the same pixels
    // as drawing everything (tests/render: bit for bit), a fraction of the fill.
    const bool still = opt.cache_static && last_pose && samePose(*last_pose, cam);
    last_pose = cam;
    if (still && !(cache_valid && cache_pose && samePose(*cache_pose, cam))) buildCache(cam);

    if (!still) {
      clearTarget(fbo_draw);
      beginMeshes();
      drawForbidden();
      std::vector<Eigen::AlignedBox2f> boxes;
      drawDynamic(f, robot, &boxes);
      drawWalls();
    } else {
      gl.BindFramebuffer(GL_READ_FRAMEBUFFER, fbo_cache);
      gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo_draw);
      gl.BlitFramebuffer(0, 0, fb_width, fb_height, 0, 0, fb_width, fb_height,
                         GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT,
                         GL_NEAREST);
      gl.BindFramebuffer(GL_FRAMEBUFFER, fbo_draw);
      gl.Viewport(0, 0, fb_width, fb_height);
      gl.Enable(GL_DEPTH_TEST);
      gl.DepthFunc(GL_LEQUAL);
      gl.Disable(GL_BLEND);
      gl.Disable(GL_CULL_FACE);
      beginMeshes();
      gl.Enable(GL_STENCIL_TEST);  // mark what the moving objects cover
      gl.StencilFunc(GL_ALWAYS, 1, 0xff);
      gl.StencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
      std::vector<Eigen::AlignedBox2f> boxes;
      drawDynamic(f, robot, &boxes);
      gl.StencilFunc(GL_EQUAL, 1, 0xff);  // the walls again, only over those pixels
      gl.StencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
      gl.Enable(GL_SCISSOR_TEST);
      for (const Eigen::AlignedBox2i& q : disjointRects(boxes)) {
        gl.Scissor(q.min().x(), q.min().y(), q.sizes().x(), q.sizes().y());
        const Eigen::AlignedBox2f rect(q.min().cast<float>(), q.max().cast<float>());
        drawWalls(&rect);
      }
      gl.Disable(GL_SCISSOR_TEST);
      gl.Disable(GL_STENCIL_TEST);
    }

    gl.Disable(GL_DEPTH_TEST);
    gl.Enable(GL_BLEND);
    gl.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    if (opt.overlay) drawText(f.overlay);
    gl.Disable(GL_BLEND);
    gl.BindVertexArray(0);
  }

  // The single-sample framebuffer holding the last frame (resolved when multisampled).
  GLuint resolved() {
    if (samples == 0) return fbo_draw;
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, fbo_draw);
    gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo_resolve);
    gl.BlitFramebuffer(0, 0, fb_width, fb_height, 0, 0, fb_width, fb_height, GL_COLOR_BUFFER_BIT,
                       GL_NEAREST);
    return fbo_resolve;
  }

  // Reads a rectangle of the bound read framebuffer into out (rows top first).
  void readRect(int x, int y, int w, int h, Image& out) {
    gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
    const std::size_t row = 4u * static_cast<std::size_t>(w);
    readback.resize(row * static_cast<std::size_t>(h));
    gl.ReadPixels(x, y, w, h, GL_RGBA, GL_UNSIGNED_BYTE, readback.data());
    out.width = w;
    out.height = h;
    out.rgba.resize(readback.size());
    for (int r = 0; r < h; ++r) {  // GL rows are bottom first
      std::memcpy(out.rgba.data() + row * static_cast<std::size_t>(r),
                  readback.data() + row * static_cast<std::size_t>(h - 1 - r), row);
    }
  }

  void readBack(Image& out) {
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, resolved());
    gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
    readRect(0, 0, fb_width, fb_height, out);
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
  }

  // The frame into the default framebuffer (a window's back buffer), 1:1 at (x, y).
  void blitToDefault(int x, int y) {
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, resolved());
    gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    gl.BlitFramebuffer(0, 0, fb_width, fb_height, x, y, x + fb_width, y + fb_height,
                       GL_COLOR_BUFFER_BIT, GL_NEAREST);
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
  }
};

Renderer::Renderer(const RendererOptions& options) : impl_(std::make_unique<Impl>()) {
  if (options.width <= 0 || options.height <= 0 || options.width > 8192 || options.height > 8192) {
    throw std::invalid_argument("render: picture size must be 1..8192 px per side");
  }
  impl_->opt = options;
  impl_->init();
}

Renderer::Renderer(std::unique_ptr<GlContext> context, const RendererOptions& options)
    : impl_(std::make_unique<Impl>()) {
  if (options.width <= 0 || options.height <= 0 || options.width > 8192 || options.height > 8192) {
    throw std::invalid_argument("render: picture size must be 1..8192 px per side");
  }
  if (!context) throw RenderUnavailable("no GL context");
  impl_->opt = options;
  impl_->ctx = std::move(context);
  impl_->init();
}

Renderer::~Renderer() = default;

void Renderer::present(const Frame& frame, int x, int y) {
  impl_->ctx->makeCurrent();
  impl_->drawFrame(frame);
  impl_->blitToDefault(x, y);
}

void Renderer::clearDefaultFramebuffer(int width, int height) {
  impl_->ctx->makeCurrent();
  GlApi& gl = impl_->gl;
  gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
  gl.Viewport(0, 0, width, height);
  gl.Disable(GL_SCISSOR_TEST);
  gl.ClearColor(kBackground[0], kBackground[1], kBackground[2], 1.0f);
  gl.Clear(GL_COLOR_BUFFER_BIT);
}

void Renderer::readDefaultFramebuffer(int x, int y, int width, int height, Image& out) {
  impl_->ctx->makeCurrent();
  impl_->gl.BindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  impl_->gl.ReadBuffer(GL_BACK);
  impl_->readRect(x, y, width, height, out);
}

Image Renderer::render(const Frame& frame) {
  Image out;
  render(frame, out);
  return out;
}

void Renderer::render(const Frame& frame, Image& out) {
  impl_->ctx->makeCurrent();
  impl_->drawFrame(frame);
  impl_->readBack(out);
}

void Renderer::resize(int width, int height) {
  if (width <= 0 || height <= 0 || width > 8192 || height > 8192) {
    throw std::invalid_argument("render: picture size must be 1..8192 px per side");
  }
  if (width == impl_->opt.width && height == impl_->opt.height) return;
  impl_->opt.width = width;
  impl_->opt.height = height;
  impl_->ctx->makeCurrent();
  impl_->makeFramebuffers();
}

const RendererOptions& Renderer::options() const { return impl_->opt; }
const std::string& Renderer::glInfo() const { return impl_->info; }
long Renderer::anatomyTriangles() const {
  long n = 0;
  for (const GpuMesh& m : impl_->anatomy.meshes) n += m.count / 3;
  return n;
}

bool offscreenAvailable(std::string* why) {
  std::string reason;
  const std::unique_ptr<GlContext> c = createOffscreenContext(&reason);
  if (!c && why) *why = reason;
  return c != nullptr;
}

}  // namespace ctr::render
