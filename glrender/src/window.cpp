// The interactive window: GLFW for the window and input, Dear ImGui for the panel, and the same
// Drawer as the offscreen renderer for the disks.
#include "fabrica/glrender/window.h"

#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>
#include <imgui_stdlib.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <memory>

#include "drawer.h"
#include "fabrica/glrender/offscreen.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/frame.h"
#include "fabrica/illustrate/polygons.h"

namespace fabrica::gl {
namespace {

using Clock = std::chrono::steady_clock;

std::string glfw_error;
void on_glfw_error(int, const char* description) { glfw_error = description; }

struct GlfwSession {
  GlfwSession() {
    glfwSetErrorCallback(on_glfw_error);
    if (!glfwInit())
      throw Error(FileLoc("fabrica view"), "cannot open a window (" +
                                               (glfw_error.empty() ? "no display" : glfw_error) +
                                               "); 'fabrica render' draws without one");
  }
  ~GlfwSession() { glfwTerminate(); }
};

glm::dvec3 rotate(const glm::dvec3& v, double angle, const glm::dvec3& axis) {
  return glm::dvec3(glm::rotate(glm::dmat4(1), angle, axis) * glm::dvec4(v, 0));
}

// Left drag: turn the camera round its target (about the image's up, then its right).
void orbit(Camera& c, double dx, double dy) {
  const glm::dvec3 up = c.image_up(), right = c.right();
  glm::dvec3 offset = c.eye - c.target, new_up = up;
  offset = rotate(offset, -dx * 0.008, up);
  offset = rotate(offset, -dy * 0.008, rotate(right, -dx * 0.008, up));
  new_up = rotate(new_up, -dy * 0.008, rotate(right, -dx * 0.008, up));
  c.eye = c.target + offset;
  c.up = new_up;
}

// Millimetres per pixel at the target.
double mm_per_pixel(const Camera& c, int height) {
  if (c.projection == Projection::orthographic) return c.height_mm / height;
  return 2 * glm::length(c.eye - c.target) * std::tan(glm::radians(c.fov_deg) / 2) / height;
}

// Right or middle drag: move the camera and its target across the view.
void pan(Camera& c, double dx, double dy, int height) {
  const glm::dvec3 shift = (-dx * c.right() + dy * c.image_up()) * mm_per_pixel(c, height);
  c.eye += shift;
  c.target += shift;
}

// Wheel: nearer or farther (perspective), a smaller or larger field (orthographic).
void zoom(Camera& c, double steps) {
  const double f = std::pow(0.88, steps);
  if (c.projection == Projection::orthographic)
    c.height_mm *= f;
  else
    c.eye = c.target + (c.eye - c.target) * f;
}

// An idle window wakes at least this often (a wait for input otherwise); after a change it runs
// kBusyFrames frames without waiting, so that the panel's widgets settle.
constexpr double kIdleWaitSeconds = 0.5;
constexpr int kBusyFrames = 3;
// The fewest points a preview thins an object to.
constexpr std::size_t kPreviewLeast = 2000;
// How long the view counts as moving after its last motion (a wheel's steps come a frame each).
constexpr std::chrono::milliseconds kMotionGrace(300);
// A first full draw quicker than this is drawn again at once, to time it without compiling.
constexpr std::chrono::duration<double, std::milli> kWarmRedraw(1000);

// The panel's width (ImGui units), and the part of a w-pixel-wide window right of it.
constexpr float kPanelWidth = 330, kPanelMargin = 8;
int free_width(int w, float framebuffer_scale) {
  const int panel = static_cast<int>((kPanelWidth + 2 * kPanelMargin) * framebuffer_scale);
  return std::max(w - panel, w / 2);
}

// The camera the window draws with: the user's, moved so that its target sits in the middle
// of the part right of the panel. Snapshots and saved scenes use the user's camera itself.
Camera beside_panel(const Camera& c, int w, int h, float framebuffer_scale) {
  Camera shown = c;
  pan(shown, (w - free_width(w, framebuffer_scale)) / 2.0, 0, h);  // the subject moves right
  return shown;
}

bool slider(const char* label, double* v, double lo, double hi, const char* format = "%.3f") {
  return ImGui::SliderScalar(label, ImGuiDataType_Double, v, &lo, &hi, format);
}

}  // namespace

void check_display() { GlfwSession glfw; }

WindowStats run_window(Scene& scene, const std::vector<PointSet>& points,
                       const std::vector<Mesh>& meshes, const Resolved& resolved,
                       const Camera& first, const WindowOptions& options) {
  if (points.size() != scene.objects.size() || meshes.size() != points.size())
    throw Error(FileLoc(scene.file), "one point set and one mesh per object are needed");
  GlfwSession glfw;
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  // Hidden until the first frame's disks are drawn (compiling the shaders, classifying every
  // object): then it shows with its picture.
  glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
  const std::string title = "Fabrica - " + scene.file.filename().string();
  std::unique_ptr<GLFWwindow, void (*)(GLFWwindow*)> window(
      glfwCreateWindow(options.width, options.height, title.c_str(), nullptr, nullptr),
      glfwDestroyWindow);
  if (!window)
    throw Error(FileLoc("fabrica view"),
                "cannot open an OpenGL 4.5 core window (" + glfw_error + ")");
  glfwMakeContextCurrent(window.get());
  glfwSwapInterval(1);

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini left in the user's folder
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForOpenGL(window.get(), true);
  ImGui_ImplOpenGL3_Init("#version 450 core");
  struct ImGuiSession {
    ~ImGuiSession() {
      ImGui_ImplOpenGL3_Shutdown();
      ImGui_ImplGlfw_Shutdown();
      ImGui::DestroyContext();
    }
  } imgui_session;

  Camera camera = first;
  int fb_w = 0, fb_h = 0;
  glfwGetFramebufferSize(window.get(), &fb_w, &fb_h);
  // A named view (or the default) is framed beside the panel, as scene_camera() frames it (the
  // scene's orthographic height kept where it gives one); an explicit eye is kept.
  if (!scene.camera.eye && fb_w > 0 && fb_h > 0)
    camera = scene_camera(scene, points, double(free_width(fb_w, 1.0f)) / fb_h);
  auto drawer = std::make_unique<Drawer>(std::max(fb_w, 1), std::max(fb_h, 1), false);
  std::vector<ViewDisks> layers(points.size());
  std::unique_ptr<bool[]> visible(new bool[points.size()]);
  for (std::size_t n = 0; n < points.size(); ++n) visible[n] = true;
  bool dirty = true, default_light = !scene.light.direction;
  glm::dvec3 light_dir = scene.light.direction.value_or(glm::dvec3(-0.5, 0.5, 0.7));
  int snap_size[2] = {scene.output.width, scene.output.height};
  std::string snap_path = "snapshot.png", status;
  double classify_ms = 0, draw_ms = 0;

  // The geometry does not change, so neither do the nesting and the label colours; the panel
  // may change the interests, opacities and order, so the rest is resolved again each time.
  auto classify_all = [&](int w, int h, const Camera& c, const std::vector<PointSet>& from) {
    FrameOptions o;
    o.make_disks = false;  // glrender makes them from the points
    o.exporter_flags = false;
    o.shown.assign(visible.get(), visible.get() + points.size());
    return classify_scene(scene, resolve(scene, resolved.nested, resolved.label_colours), from,
                          meshes, c, {w, h}, o)
        .layers;
  };

  // Previews while the view moves (WindowOptions::preview_ms): the point objects thinned to
  // `preview_share` of their points (`preview_points` in all), made again when the share wanted
  // is 1.5x off.
  std::vector<PointSet> previews(points.size());
  double preview_share = 0, full_ms = 0, preview_ms = 0;  // the last full and preview draws
  std::size_t preview_points = 0;
  // Whether full_ms tells what a full draw costs: the first also compiles the shaders, so one
  // quicker than kWarmRedraw is drawn again at once to be timed; a slower one is slow anyway.
  bool warm = false;
  auto make_previews = [&](double share) {
    preview_points = 0;
    for (std::size_t n = 0; n < points.size(); ++n)
      if (meshes[n].triangles.empty()) {  // a polygon object draws its mesh
        previews[n] = thinned(
            points[n], std::max<std::size_t>(kPreviewLeast, std::size_t(share * points[n].size())));
        preview_points += previews[n].size();
      }
    preview_share = share;
  };
  Clock::time_point last_motion{};  // of the last frame that moved the view

  WindowStats stats;  // stats.last_preview: a preview is on screen
  for (std::size_t n = 0; n < points.size(); ++n)
    if (meshes[n].triangles.empty()) stats.points += points[n].size();
  int last_change = 0;  // the last frame that drew the disks or moved the view
  // Frames still to run without waiting for input after a draw, so that the panel's widgets
  // settle; a screenshot's frames never wait.
  int busy = 0;
  double wait = 0;     // how long this frame may wait for input (0: not at all)
  bool shown = false;  // the window shows once the first frame's disks are drawn
  while (!glfwWindowShouldClose(window.get())) {
    if (wait > 0 && busy == 0 && options.screenshot.empty())
      glfwWaitEventsTimeout(wait);  // nothing to draw until something happens
    else
      glfwPollEvents();
    busy = std::max(0, busy - 1);
    int w = 0, h = 0;
    glfwGetFramebufferSize(window.get(), &w, &h);
    if (w <= 0 || h <= 0) {  // minimised: wait for the window to come back
      glfwWaitEvents();
      continue;
    }
    if (w != fb_w || h != fb_h) {
      fb_w = w, fb_h = h;
      drawer->resize(w, h);
      dirty = true;
    }
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();

    ImGuiIO& io = ImGui::GetIO();
    const float scale = io.DisplayFramebufferScale.x > 0 ? io.DisplayFramebufferScale.x : 1.0f;
    if (!io.WantCaptureMouse) {
      const double sx = double(w) / std::max(1.0f, io.DisplaySize.x);  // framebuffer pixels
      const bool still = io.MouseDelta.x == 0 && io.MouseDelta.y == 0;
      if (ImGui::IsMouseDragging(ImGuiMouseButton_Left) && !still) {
        orbit(camera, io.MouseDelta.x, io.MouseDelta.y);
        dirty = true;
      }
      if ((ImGui::IsMouseDragging(ImGuiMouseButton_Right) ||
           ImGui::IsMouseDragging(ImGuiMouseButton_Middle)) &&
          !still) {
        pan(camera, io.MouseDelta.x * sx, io.MouseDelta.y * sx, h);
        dirty = true;
      }
      if (io.MouseWheel != 0) {
        zoom(camera, io.MouseWheel);
        dirty = true;
      }
    }

    ImGui::SetNextWindowPos(ImVec2(kPanelMargin, kPanelMargin), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(kPanelWidth, io.DisplaySize.y - 2 * kPanelMargin),
                             ImGuiCond_FirstUseEver);
    ImGui::Begin("Fabrica");
    ImGui::TextUnformatted("View");
    static const AnatomicalView views[] = {AnatomicalView::anterior, AnatomicalView::posterior,
                                           AnatomicalView::left,     AnatomicalView::right,
                                           AnatomicalView::superior, AnatomicalView::inferior};
    for (int k = 0; k < 6; ++k) {
      if (k % 3) ImGui::SameLine();
      if (ImGui::Button(to_string(views[k]).c_str(), ImVec2(95, 0))) {
        camera = frame(views[k], points, double(free_width(w, scale)) / h, camera.projection,
                       camera.fov_deg);
        dirty = true;
      }
    }
    bool ortho = camera.projection == Projection::orthographic;
    if (ImGui::Checkbox("orthographic", &ortho)) {
      if (ortho) camera.height_mm = mm_per_pixel(camera, h) * h;
      camera.projection = ortho ? Projection::orthographic : Projection::perspective;
      dirty = true;
    }
    if (!ortho) dirty |= slider("field of view", &camera.fov_deg, 5, 90, "%.0f deg");

    ImGui::Separator();
    ImGui::TextWrapped("Light (camera space: x right, y up, z toward you)");
    if (ImGui::Checkbox("default: upper left, behind the viewer", &default_light)) dirty = true;
    if (!default_light) {
      bool moved = slider("x", &light_dir.x, -1, 1);
      moved |= slider("y", &light_dir.y, -1, 1);
      moved |= slider("z", &light_dir.z, -1, 1);
      dirty |= moved;
    }
    if (default_light)
      scene.light.direction.reset();
    else if (glm::length(light_dir) > 1e-6)
      scene.light.direction = glm::normalize(light_dir);

    for (std::size_t n = 0; n < scene.objects.size(); ++n) {
      ObjectSpec& o = scene.objects[n];
      ImGui::PushID(static_cast<int>(n));
      if (ImGui::CollapsingHeader(o.name.c_str(), n == 0 ? ImGuiTreeNodeFlags_DefaultOpen : 0)) {
        bool changed = ImGui::Checkbox("visible", &visible[n]);
        // The colour drawn (the label table's where the object takes it); edited, the object's own.
        static const std::optional<glm::vec3> no_label;
        glm::vec4 drawn =
            drawn_object(o,
                         n < resolved.label_colours.size() ? resolved.label_colours[n] : no_label)
                .color;
        if (ImGui::ColorEdit3("colour", &drawn.r)) {
          o.color = drawn;
          o.color_from_labels = false;
          changed = true;
        }
        changed |= ImGui::ColorEdit3("line", &o.silhouette.color.r);
        changed |= slider("opacity", &o.opacity, 0, 1);
        changed |= ImGui::Checkbox("silhouette", &o.silhouette.draw);
        changed |= ImGui::Checkbox("cull hidden back faces", &o.cull);
        changed |= slider("T_sil", &o.silhouette.threshold, 0, 1);
        changed |= slider("S_all", &o.scale, 0.2, 4);
        changed |= slider("S_sil", &o.silhouette.scale, 0.2, 4);
        changed |= slider("line width px", &o.silhouette.width, 0.1, 10, "%.1f");
        static const SceneShading kShadings[] = {SceneShading::none, SceneShading::standard,
                                                 SceneShading::halftone, SceneShading::cool_warm,
                                                 SceneShading::discrete};
        static const std::string kWords[] = {to_string(kShadings[0]), to_string(kShadings[1]),
                                             to_string(kShadings[2]), to_string(kShadings[3]),
                                             to_string(kShadings[4])};
        static const char* const kNames[] = {kWords[0].c_str(), kWords[1].c_str(),
                                             kWords[2].c_str(), kWords[3].c_str(),
                                             kWords[4].c_str()};
        int shading = 0;
        for (int k = 0; k < 5; ++k)
          if (o.shading == kShadings[k]) shading = k;
        if (ImGui::Combo("shading", &shading, kNames, 5)) {
          o.shading = kShadings[shading];
          changed = true;
        }
        const bool discrete = o.shading == SceneShading::discrete;
        if (o.shading == SceneShading::cool_warm || discrete) {
          int levels = shade_levels(o);
          if (ImGui::SliderInt("levels", &levels, 2, discrete ? 8 : 64)) {
            o.shade.levels = levels;
            changed = true;
          }
        }
        if (o.shading == SceneShading::standard || discrete)
          changed |= slider("ambient", &o.shade.ambient, 0, 1);
        if (o.shading == SceneShading::cool_warm) {
          changed |= ImGui::ColorEdit3("cool", &o.shade.cool.r);
          changed |= ImGui::ColorEdit3("warm", &o.shade.warm.r);
          changed |= slider("blend", &o.shade.blend, 0, 1);
        }
        changed |= slider("noise", &o.noise.amount, 0, 1);
        if (o.noise.amount > 0) {
          changed |= slider("noise mm", &o.noise.scale, 0.5, 50, "%.1f");
          changed |= ImGui::SliderInt("seed", &o.noise.seed, 0, 100);
        }
        if (o.shading == SceneShading::halftone) {
          changed |= slider("I_shd", &o.halftone.intensity, 0, 2);
          changed |= slider("A_shd", &o.halftone.area, 0, 2);
          changed |= slider("n", &o.halftone.exponent, 0.1, 4);
        }
        dirty |= changed;
      }
      ImGui::PopID();
    }

    ImGui::Separator();
    ImGui::InputInt2("snapshot size", snap_size);
    ImGui::InputText("snapshot file", &snap_path);
    if (ImGui::Button("Snapshot")) {
      try {
        const int sw = std::clamp(snap_size[0], 1, kMaxImageSide),
                  sh = std::clamp(snap_size[1], 1, kMaxImageSide);
        // The view as the window frames it, at the snapshot's aspect.
        Camera c = camera;
        const auto snap_layers = classify_all(sw, sh, c, points);
        std::unique_ptr<Drawer> tiles;
        Image im = render_tiled(
            [&](const Region& region, int tw, int th) {
              if (!tiles) tiles = std::make_unique<Drawer>(tw, th, false);
              tiles->draw(snap_layers, c, scene.output.background, region);
              return tiles->read();
            },
            sw, sh, {}, kTileSize, false, kPrintSupersample);
        tiles.reset();
        write_png(im, snap_path, scene.output.dpi);
        status =
            "wrote " + snap_path + " (" + std::to_string(sw) + " x " + std::to_string(sh) + ")";
      } catch (const std::exception& e) {
        status = e.what();
      }
    }
    ImGui::SameLine();
    if (ImGui::Button("Save scene")) {
      try {
        store_camera(scene, camera);
        write_scene_file(scene);
        status = "saved " + scene.file.string();
      } catch (const std::exception& e) {
        status = e.what();
      }
    }
    ImGui::TextWrapped("%s", status.c_str());
    std::size_t disks = 0, triangles = 0;
    for (const auto& l : layers) {
      disks += l.occluder_count() + l.silhouette_count() + l.halftone_count();
      triangles += l.polygons.triangles.size();
    }
    if (triangles > 0)
      ImGui::Text("%zu disks  %zu triangles  classify %.0f ms  draw %.0f ms", disks, triangles,
                  classify_ms, draw_ms);
    else
      ImGui::Text("%zu disks  classify %.0f ms  draw %.0f ms", disks, classify_ms, draw_ms);
    if (stats.last_preview) ImGui::Text("moving: %zu of %zu points", preview_points, stats.points);
    ImGui::TextUnformatted("drag: orbit   right drag: pan   wheel: zoom");
    ImGui::End();

    // The disks are classified and drawn only when something changed; otherwise the picture
    // the drawer kept is shown again under the panel. The view moves while it is dragged, a
    // widget is held down, or the wheel turns; a wheel turns a step a frame, so the motion lasts
    // kMotionGrace past the last step (a turn of steps is one motion, previewed throughout).
    const auto now = Clock::now();
    const bool motion = (ImGui::IsAnyItemActive() && ImGui::IsAnyMouseDown()) ||
                        (!io.WantCaptureMouse &&
                         (ImGui::IsMouseDragging(ImGuiMouseButton_Left) ||
                          ImGui::IsMouseDragging(ImGuiMouseButton_Right) ||
                          ImGui::IsMouseDragging(ImGuiMouseButton_Middle) || io.MouseWheel != 0));
    if (motion) last_motion = now, last_change = stats.frames + 1;
    const bool moving = motion || now - last_motion < kMotionGrace;
    if (stats.last_preview && !moving) dirty = true;  // the motion is over: the full picture
    if (dirty) {
      const bool preview = moving && warm && options.preview_ms > 0 && full_ms > options.preview_ms;
      if (preview) {
        // The share of the points a frame of preview_ms has time for. A frame costs a fixed
        // part (the framebuffers, the panel, polygon objects) and a part that goes by the
        // points: fitted to the last full and preview draws once a preview of this share has
        // been timed (before, the full draw's alone), thinned again where it is 1.5x off.
        auto fit = [](double share) { return std::clamp(share, 1e-3, 1.0); };
        if (preview_share == 0) {
          make_previews(fit(options.preview_ms / full_ms));
        } else if (preview_ms > 0 && preview_share < 1) {
          const double per_share = std::max(1e-6, (full_ms - preview_ms) / (1 - preview_share));
          const double fixed = std::max(0.0, preview_ms - per_share * preview_share);
          const double share = fit((options.preview_ms - fixed) / per_share);
          if (share < preview_share / 1.5 || share > 1.5 * preview_share) make_previews(share);
        }
      }
      const auto t0 = Clock::now();
      layers = classify_all(w, h, beside_panel(camera, w, h, scale), preview ? previews : points);
      const auto t1 = Clock::now();
      classify_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
      drawer->draw(layers, beside_panel(camera, w, h, scale), scene.output.background);
      glFinish();
      draw_ms = std::chrono::duration<double, std::milli>(Clock::now() - t1).count();
      (preview ? preview_ms : full_ms) = classify_ms + draw_ms;
      (preview ? stats.preview_ms : stats.full_ms) += classify_ms + draw_ms;
      if (!preview && !warm) {
        warm = stats.disk_draws > 0 || full_ms >= kWarmRedraw.count();
        dirty = !warm;  // the next frame draws them again, warm
      } else {
        dirty = false;
      }
      ++stats.disk_draws;
      stats.preview_draws += preview;
      if (preview) stats.fewest_points = std::min(stats.fewest_points, preview_points);
      stats.last_preview = preview;
      last_change = stats.frames + 1;
      busy = kBusyFrames;
      if (!shown) glfwShowWindow(window.get()), shown = true;
    }
    // Until the next event, or the end of a motion's grace, which brings the full picture.
    wait = moving && !motion
               ? std::max(0.001,
                          std::chrono::duration<double>(kMotionGrace - (now - last_motion)).count())
               : kIdleWaitSeconds;
    glBindFramebuffer(GL_READ_FRAMEBUFFER, drawer->framebuffer());
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, w, h);
    ImGui::Render();
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    ++stats.frames;

    if (!options.screenshot.empty() && stats.frames - last_change + 1 >= options.frames) {
      Image im;
      im.width = w;
      im.height = h;
      im.rgba.resize(std::size_t(w) * h * 4);
      glPixelStorei(GL_PACK_ALIGNMENT, 1);
      glReadBuffer(GL_BACK);
      glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, im.rgba.data());
      const std::size_t row = std::size_t(w) * 4;
      for (int y = 0; y < h / 2; ++y)
        std::swap_ranges(im.rgba.begin() + y * row, im.rgba.begin() + (y + 1) * row,
                         im.rgba.begin() + (h - 1 - y) * row);
      for (std::size_t i = 3; i < im.rgba.size(); i += 4) im.rgba[i] = 255;  // the window is opaque
      write_png(im, options.screenshot, scene.output.dpi);
      break;
    }
    glfwSwapBuffers(window.get());
  }
  drawer.reset();  // its GL objects, while the context is current
  return stats;
}

}  // namespace fabrica::gl
