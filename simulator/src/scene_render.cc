#include "grtc/sim/scene_render.h"

#include <cairo-svg.h>
#include <cairo.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <memory>
#include <numbers>

#include "grtc/common/errors.h"
#include "scene_draw.h"

namespace grtc::sim {
namespace {

constexpr double kPi = std::numbers::pi;

using Point = std::array<double, 2>;  // world x, y (metres)
using Polygon = std::vector<Point>;

struct Rgba {
  double r, g, b, a = 1.0;
};

constexpr Rgba kTableFill{0.93, 0.91, 0.86};
constexpr Rgba kInteriorFill{0.97, 0.95, 0.90};
constexpr Rgba kWallFill{0.55, 0.40, 0.26};
constexpr Rgba kGoalFill{0.25, 0.70, 0.32};
constexpr Rgba kOtherFill{0.95, 0.62, 0.25};
constexpr Rgba kOutline{0.15, 0.15, 0.15};
constexpr Rgba kRobotFill{0.45, 0.48, 0.55, 0.55};
constexpr Rgba kRobotVisualFill{0.30, 0.30, 0.35, 0.25};
constexpr Rgba kPath{0.10, 0.30, 0.85};
constexpr Rgba kMarker{0.85, 0.10, 0.10};
constexpr Rgba kTarget{0.55, 0.20, 0.70};
constexpr Rgba kTargetFill{0.55, 0.20, 0.70, 0.12};
constexpr Rgba kTrail{0.10, 0.30, 0.85, 0.75};

constexpr double kMarginLeft = 70, kMarginRight = 24, kMarginTop = 58, kMarginBottom = 62;

Polygon convexHull(Polygon pts) {
  // Andrew's monotone chain; the input is a handful of projected box corners.
  std::sort(pts.begin(), pts.end());
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  auto cross = [](const Point& o, const Point& a, const Point& b) {
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  };
  Polygon hull(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);
  return hull;
}

/// The top-down outline of a box (or plane: z half-size 0) geom.
Polygon boxFootprint(const mjtNum* pos, const mjtNum* mat, const mjtNum* half) {
  Polygon corners;
  for (int sx : {-1, 1})
    for (int sy : {-1, 1})
      for (int sz : {-1, 1}) {
        const double l[3] = {sx * half[0], sy * half[1], sz * half[2]};
        // geom_xmat is row-major: world = mat * local.
        corners.push_back({pos[0] + mat[0] * l[0] + mat[1] * l[1] + mat[2] * l[2],
                           pos[1] + mat[3] * l[0] + mat[4] * l[1] + mat[5] * l[2]});
      }
  return convexHull(corners);
}

Polygon rectangle(const Pose2& p, double half_x, double half_y) {
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  Polygon out;
  for (auto [u, v] : {std::pair{1, 1}, {-1, 1}, {-1, -1}, {1, -1}})
    out.push_back({p.x + c * u * half_x - s * v * half_y, p.y + s * u * half_x + c * v * half_y});
  return out;
}

/// Moves a world point rigidly with the robot from pose `from` to pose `to`.
Point carry(const Point& p, const Pose2& from, const Pose2& to) {
  const double dyaw = to.yaw - from.yaw, c = std::cos(dyaw), s = std::sin(dyaw);
  const double rx = p[0] - from.x, ry = p[1] - from.y;
  return {to.x + c * rx - s * ry, to.y + s * rx + c * ry};
}

Pose2 compose(const Pose2& a, const Pose2& b) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  return {a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, a.yaw + b.yaw};
}

/// World-to-device mapping plus the drawing primitives the picture uses.
class Painter {
 public:
  Painter(cairo_t* cr, const RenderView& v) : cr_(cr), v_(v) {}

  double width() const { return kMarginLeft + kMarginRight + (v_.x_max - v_.x_min) * v_.pixels_per_m; }
  double height() const { return kMarginTop + kMarginBottom + (v_.y_max - v_.y_min) * v_.pixels_per_m; }
  double px(double x) const { return kMarginLeft + (x - v_.x_min) * v_.pixels_per_m; }
  double py(double y) const { return kMarginTop + (v_.y_max - y) * v_.pixels_per_m; }
  double metres(double m) const { return m * v_.pixels_per_m; }
  const RenderView& view() const { return v_; }
  cairo_t* cr() const { return cr_; }

  void colour(const Rgba& c) const { cairo_set_source_rgba(cr_, c.r, c.g, c.b, c.a); }
  void dashed(bool on) const {
    const double dash[2] = {6.0, 4.0};
    cairo_set_dash(cr_, on ? dash : nullptr, on ? 2 : 0, 0);
  }
  void finish(const Rgba* fill, const Rgba* stroke, double line_px) const {
    if (fill) {
      colour(*fill);
      if (stroke)
        cairo_fill_preserve(cr_);  // keep the path for the outline
      else
        cairo_fill(cr_);
    }
    if (stroke) {
      colour(*stroke);
      cairo_set_line_width(cr_, line_px);
      cairo_stroke(cr_);
    }
  }
  void polygon(const Polygon& pts, const Rgba* fill, const Rgba* stroke, double line_px = 1.2) const {
    if (pts.empty()) return;
    cairo_new_path(cr_);
    for (const Point& p : pts) cairo_line_to(cr_, px(p[0]), py(p[1]));
    cairo_close_path(cr_);
    finish(fill, stroke, line_px);
  }
  void circle(double x, double y, double r_m, const Rgba* fill, const Rgba* stroke,
              double line_px = 1.2) const {
    cairo_new_path(cr_);
    cairo_arc(cr_, px(x), py(y), metres(r_m), 0, 2 * kPi);
    finish(fill, stroke, line_px);
  }
  void line(double x0, double y0, double x1, double y1, const Rgba& c, double line_px) const {
    cairo_new_path(cr_);
    cairo_move_to(cr_, px(x0), py(y0));
    cairo_line_to(cr_, px(x1), py(y1));
    colour(c);
    cairo_set_line_width(cr_, line_px);
    cairo_stroke(cr_);
  }
  /// Text at device coordinates; align 0 left, 0.5 centre, 1 right (and
  /// vertically centred on dy).
  void text(double dx, double dy, const std::string& s, double size_px, double align,
            const Rgba& c = kOutline, bool bold = false) const {
    cairo_select_font_face(cr_, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                           bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr_, size_px);
    cairo_text_extents_t e;
    cairo_text_extents(cr_, s.c_str(), &e);
    colour(c);
    cairo_move_to(cr_, dx - align * e.x_advance, dy - e.y_bearing - 0.5 * e.height);
    cairo_show_text(cr_, s.c_str());
  }

 private:
  cairo_t* cr_;
  RenderView v_;
};

/// Grid spacing: the finest of these with labels at least 100 px apart.
double gridStep(const Painter& p) {
  for (double s : {0.05, 0.1, 0.25, 0.5})
    if (p.metres(s) >= 100) return s;
  return 1.0;
}

void drawGridLines(const Painter& p) {
  const RenderView& v = p.view();
  const double step = gridStep(p);
  const Rgba grid{0.80, 0.80, 0.80};
  for (int i = static_cast<int>(std::ceil(v.x_min / step)); i * step <= v.x_max; ++i)
    p.line(i * step, v.y_min, i * step, v.y_max, grid, 0.7);
  for (int i = static_cast<int>(std::ceil(v.y_min / step)); i * step <= v.y_max; ++i)
    p.line(v.x_min, i * step, v.x_max, i * step, grid, 0.7);
}

void drawAxisLabels(const Painter& p) {
  const RenderView& v = p.view();
  const double step = gridStep(p);
  for (int i = static_cast<int>(std::ceil(v.x_min / step)); i * step <= v.x_max; ++i)
    p.text(p.px(i * step), p.py(v.y_min) + 12, fmt::format("{:g}", i * step), 11, 0.5);
  for (int i = static_cast<int>(std::ceil(v.y_min / step)); i * step <= v.y_max; ++i)
    p.text(p.px(v.x_min) - 6, p.py(i * step), fmt::format("{:g}", i * step), 11, 1.0);
  p.text(0.5 * (p.px(v.x_min) + p.px(v.x_max)), p.py(v.y_min) + 32, "world x [m]", 12, 0.5);
  cairo_save(p.cr());
  cairo_translate(p.cr(), 16, 0.5 * (p.py(v.y_min) + p.py(v.y_max)));
  cairo_rotate(p.cr(), -kPi / 2);
  p.text(0, 0, "world y [m]", 12, 0.5);
  cairo_restore(p.cr());
}

void drawScaleBar(const Painter& p) {
  const RenderView& v = p.view();
  const double len = 0.1, x1 = p.px(v.x_max) - 20, x0 = x1 - p.metres(len), y = p.py(v.y_min) - 22;
  const Rgba white{1, 1, 1, 0.85};
  cairo_rectangle(p.cr(), x0 - 8, y - 20, x1 - x0 + 16, 30);
  p.finish(&white, nullptr, 0);
  cairo_new_path(p.cr());
  cairo_move_to(p.cr(), x0, y);
  cairo_line_to(p.cr(), x1, y);
  for (double x : {x0, x1}) {
    cairo_move_to(p.cr(), x, y - 4);
    cairo_line_to(p.cr(), x, y + 4);
  }
  p.finish(nullptr, &kOutline, 2.0);
  p.text(0.5 * (x0 + x1), y - 11, "0.1 m", 11, 0.5);
}

/// Table first, then the shelf interior, then walls and other obstacles.
void drawStatic(const Painter& p, const World& w) {
  const mjModel* m = w.model();
  const mjData* d = w.data();
  const ShelfInterior& s = w.scene().shelf();
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {
      p.dashed(true);
      p.polygon({{s.x_min, s.y_min}, {s.x_max, s.y_min}, {s.x_max, s.y_max}, {s.x_min, s.y_max}},
                &kInteriorFill, &kWallFill, 1.0);
      p.dashed(false);
    }
    for (int g = 0; g < m->ngeom; ++g) {
      const bool plane = m->geom_type[g] == mjGEOM_PLANE;
      if (w.scene().geomRole(g) != GeomRole::kStatic || plane != (pass == 0)) continue;
      const mjtNum* pos = d->geom_xpos + 3 * g;
      const mjtNum* mat = d->geom_xmat + 9 * g;
      const mjtNum* size = m->geom_size + 3 * g;
      if (plane) {
        const mjtNum half[3] = {size[0], size[1], 0};
        if (size[0] > 0 && size[1] > 0) p.polygon(boxFootprint(pos, mat, half), &kTableFill, nullptr);
      } else if (m->geom_type[g] == mjGEOM_BOX) {
        p.polygon(boxFootprint(pos, mat, size), &kWallFill, &kOutline, 0.8);
      } else {  // other static shapes: their bounding circle
        p.circle(pos[0], pos[1], m->geom_rbound[g], &kWallFill, &kOutline, 0.8);
      }
    }
  }
}

void drawObjects(const Painter& p, const World& w) {
  const mjModel* m = w.model();
  const mjData* d = w.data();
  const double font = std::clamp(0.016 * p.view().pixels_per_m, 9.0, 18.0);
  for (const MovableObject& o : w.scene().objects()) {
    const mjtNum* pos = d->geom_xpos + 3 * o.geom_id;
    const Rgba& fill = o.is_goal ? kGoalFill : kOtherFill;
    if (o.shape == ObjectShape::kCylinder)
      p.circle(pos[0], pos[1], m->geom_size[3 * o.geom_id], &fill, &kOutline);
    else
      p.polygon(boxFootprint(pos, d->geom_xmat + 9 * o.geom_id, m->geom_size + 3 * o.geom_id), &fill,
                &kOutline);
    p.text(p.px(pos[0]), p.py(pos[1]), o.name, font, 0.5, kOutline, o.is_goal);
  }
}

/// Box geoms of the robot's body tree, top-down footprints in the order a
/// camera above sees them (lowest top first).
std::vector<std::pair<int, Polygon>> robotFootprints(const World& w) {
  const mjModel* m = w.model();
  const mjData* d = w.data();
  std::vector<std::pair<double, int>> order;
  for (int g = 0; g < m->ngeom; ++g)
    if (m->geom_type[g] == mjGEOM_BOX && m->body_rootid[m->geom_bodyid[g]] == w.scene().robotBodyId())
      order.push_back({d->geom_xpos[3 * g + 2] + m->geom_rbound[g], g});
  std::sort(order.begin(), order.end());
  std::vector<std::pair<int, Polygon>> out;
  for (auto [top, g] : order)
    out.push_back({g, boxFootprint(d->geom_xpos + 3 * g, d->geom_xmat + 9 * g, m->geom_size + 3 * g)});
  return out;
}

void drawRobot(const Painter& p, const World& w) {
  for (const auto& [g, poly] : robotFootprints(w)) {
    const bool collides = w.scene().geomRole(g) == GeomRole::kRobot;
    p.polygon(poly, collides ? &kRobotFill : &kRobotVisualFill, &kOutline, collides ? 1.2 : 0.8);
  }
  const Pose2 grip = w.gripperPose();
  const double arm = 0.012;
  p.line(grip.x - arm, grip.y, grip.x + arm, grip.y, kMarker, 1.5);
  p.line(grip.x, grip.y - arm, grip.x, grip.y + arm, kMarker, 1.5);
  const Pose2 base = w.robotPose();
  p.circle(base.x, base.y, 0.008, &kMarker, nullptr);
  p.text(p.px(base.x), p.py(base.y) + 14, "robot base", 11, 0.5);
}

void drawPath(const Painter& p, const World& w, const std::vector<PathState>& path) {
  const Scene& scene = w.scene();
  const PathState& last = path.back();
  // Objects: a thin line from the first pose to the last, the last dashed.
  p.dashed(true);
  for (size_t i = 0; i < scene.objects().size(); ++i) {
    const MovableObject& o = scene.objects()[i];
    const Pose2& a = path.front().objects[i];
    const Pose2& b = last.objects[i];
    const Rgba& c = o.is_goal ? kGoalFill : Rgba{0.75, 0.40, 0.05};
    if (o.shape == ObjectShape::kCylinder) {
      p.circle(b.x, b.y, o.footprint_radius_m, nullptr, &c, 1.6);
    } else {
      const mjtNum* half = scene.model()->geom_size + 3 * o.geom_id;
      p.polygon(rectangle(b, half[0], half[1]), nullptr, &c, 1.6);
    }
    if (std::hypot(b.x - a.x, b.y - a.y) > 0.005) p.line(a.x, a.y, b.x, b.y, c, 1.0);
  }
  // The final robot outline: today's footprints carried to the final pose.
  const Pose2 now = w.robotPose();
  for (const auto& [g, poly] : robotFootprints(w)) {
    if (scene.geomRole(g) != GeomRole::kRobot) continue;
    Polygon moved;
    for (const Point& q : poly) moved.push_back(carry(q, now, last.robot));
    p.polygon(moved, nullptr, &kPath, 1.2);
  }
  p.dashed(false);
  // The gripper reference point, a dot per state.
  cairo_new_path(p.cr());
  for (const PathState& s : path) {
    const Pose2 g = compose(s.robot, scene.gripperInBase());
    cairo_line_to(p.cr(), p.px(g.x), p.py(g.y));
  }
  p.finish(nullptr, &kPath, 2.0);
  for (const PathState& s : path) {
    const Pose2 g = compose(s.robot, scene.gripperInBase());
    cairo_new_path(p.cr());
    cairo_arc(p.cr(), p.px(g.x), p.py(g.y), 3.0, 0, 2 * kPi);
    p.finish(&kPath, nullptr, 0);
  }
}

// Under the objects: a pushed object is seen entering its disc.
void drawTarget(const Painter& p, const TargetDisc& t) {
  p.dashed(true);
  p.circle(t.x, t.y, t.radius_m, &kTargetFill, &kTarget, 1.6);
  p.dashed(false);
  const double arm = 0.015;
  p.line(t.x - arm, t.y - arm, t.x + arm, t.y + arm, kTarget, 1.5);
  p.line(t.x - arm, t.y + arm, t.x + arm, t.y - arm, kTarget, 1.5);
}

void drawTrail(const Painter& p, const std::vector<std::array<double, 2>>& trail) {
  if (trail.size() < 2) return;
  cairo_new_path(p.cr());
  for (const auto& q : trail) cairo_line_to(p.cr(), p.px(q[0]), p.py(q[1]));
  cairo_set_line_join(p.cr(), CAIRO_LINE_JOIN_ROUND);
  p.finish(nullptr, &kTrail, 2.0);
}

// A caption line shrinks to fit the picture's width rather than run off it.
void captionLine(const Painter& p, double y, const std::string& s, double size_px, bool bold) {
  cairo_select_font_face(p.cr(), "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(p.cr(), size_px);
  cairo_text_extents_t e;
  cairo_text_extents(p.cr(), s.c_str(), &e);
  const double room = p.width() - kMarginLeft - kMarginRight;
  if (e.x_advance > room) size_px *= room / e.x_advance;
  p.text(kMarginLeft, y, s, size_px, 0.0, kOutline, bold);
}

void drawHeader(const Painter& p, const World& w, const RenderOptions& opts) {
  if (!opts.caption.empty()) {
    captionLine(p, 18, opts.caption[0], 15, true);
    if (opts.caption.size() > 1) captionLine(p, 40, opts.caption[1], 12, false);
    return;
  }
  const Scene& s = w.scene();
  const Pose2 base = w.robotPose();
  p.text(kMarginLeft, 18, opts.title.empty() ? s.label() : opts.title, 15, 0.0, kOutline, true);
  std::string sub = fmt::format("{} objects, goal {}; robot base ({:.3f}, {:.3f}, {:.1f} deg)",
                                s.objects().size(), s.goal().name, base.x, base.y,
                                base.yaw * 180.0 / kPi);
  if (!opts.path.empty()) sub += fmt::format("; plan: {} states", opts.path.size());
  p.text(kMarginLeft, 40, sub, 12, 0.0);
  // Legend, right-aligned in the top margin.
  double x = p.width() - kMarginRight;
  auto entry = [&](const std::string& label, const Rgba& c, bool dashed_line) {
    cairo_select_font_face(p.cr(), "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(p.cr(), 12);
    cairo_text_extents_t e;
    cairo_text_extents(p.cr(), label.c_str(), &e);
    x -= e.x_advance;
    p.text(x, 30, label, 12, 0.0);
    x -= 22;
    p.dashed(dashed_line);
    cairo_rectangle(p.cr(), x, 24, 16, 12);
    p.finish(dashed_line ? nullptr : &c, dashed_line ? &c : &kOutline, dashed_line ? 1.6 : 0.8);
    p.dashed(false);
    x -= 18;
  };
  if (!opts.path.empty()) entry("plan end", kPath, true);
  entry("wall", kWallFill, false);
  entry("robot", kRobotFill, false);
  entry("other object", kOtherFill, false);
  entry("goal", kGoalFill, false);
}

void draw(cairo_t* cr, const Painter& p, const World& w, const RenderOptions& opts) {
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  const RenderView& v = p.view();
  // Clip world drawing to the view; labels and header live in the margins.
  cairo_save(cr);
  cairo_rectangle(cr, p.px(v.x_min), p.py(v.y_max), p.metres(v.x_max - v.x_min), p.metres(v.y_max - v.y_min));
  cairo_clip(cr);
  drawStatic(p, w);
  drawGridLines(p);  // over the table, under objects and robot
  if (opts.target) drawTarget(p, *opts.target);
  drawObjects(p, w);
  drawRobot(p, w);
  if (!opts.path.empty()) drawPath(p, w, opts.path);
  drawTrail(p, opts.trail);
  drawScaleBar(p);
  cairo_restore(cr);
  drawAxisLabels(p);
  cairo_rectangle(cr, p.px(v.x_min), p.py(v.y_max), p.metres(v.x_max - v.x_min), p.metres(v.y_max - v.y_min));
  p.finish(nullptr, &kOutline, 1.0);
  drawHeader(p, w, opts);
}

std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

using SurfacePtr = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;
using ContextPtr = std::unique_ptr<cairo_t, decltype(&cairo_destroy)>;

void check(cairo_status_t status, const std::string& path) {
  if (status != CAIRO_STATUS_SUCCESS)
    throw InputError(fmt::format("render output {}: cannot write ({})", path, cairo_status_to_string(status)));
}

}  // namespace

void renderScene(const World& world, const std::string& out_path, const RenderOptions& opts) {
  const std::string ext = lowerExtension(out_path);
  if (ext != ".png" && ext != ".svg")
    throw InputError(fmt::format("render output {}: unknown extension '{}' (use .png or .svg)", out_path,
                                 ext.empty() ? "(none)" : ext));
  const RenderView& v = opts.view;
  detail::checkView(v, "render output " + out_path);
  for (size_t i = 0; i < opts.path.size(); ++i)
    if (opts.path[i].objects.size() != world.scene().objects().size())
      throw InputError(fmt::format("render output {}: path state {} has {} object poses, the scene has {}",
                                   out_path, i, opts.path[i].objects.size(), world.scene().objects().size()));

  const Painter sizing(nullptr, v);
  const int w = static_cast<int>(std::ceil(sizing.width())), h = static_cast<int>(std::ceil(sizing.height()));
  SurfacePtr surface(ext == ".png" ? cairo_image_surface_create(CAIRO_FORMAT_ARGB32, w, h)
                                   : cairo_svg_surface_create(out_path.c_str(), w, h),
                     cairo_surface_destroy);
  check(cairo_surface_status(surface.get()), out_path);
  {
    // Geom poses come from kinematics, which a restored snapshot leaves stale:
    // draw a scratch copy brought up to date, so `world` stays untouched.
    World current(world.scenePtr(), world.limits());
    current.restore(world.snapshot());
    current.checkState();
    ContextPtr cr(cairo_create(surface.get()), cairo_destroy);
    draw(cr.get(), Painter(cr.get(), v), current, opts);
    check(cairo_status(cr.get()), out_path);
  }
  if (ext == ".png") check(cairo_surface_write_to_png(surface.get(), out_path.c_str()), out_path);
  cairo_surface_finish(surface.get());  // SVG: flushes the file
  check(cairo_surface_status(surface.get()), out_path);
}

namespace detail {

void drawScene(cairo_t* cr, const RenderView& view, const World& world, const RenderOptions& opts) {
  draw(cr, Painter(cr, view), world, opts);
}

std::array<double, 2> pictureSize(const RenderView& view) {
  const Painter p(nullptr, view);
  return {p.width(), p.height()};
}

std::array<double, 4> worldRect(const RenderView& v) {
  const Painter p(nullptr, v);
  return {p.px(v.x_min), p.py(v.y_max), p.px(v.x_max), p.py(v.y_min)};
}

void checkCairo(cairo_status_t status, const std::string& what) { check(status, what); }

void checkView(const RenderView& v, const std::string& what) {
  if (!(v.x_min < v.x_max && v.y_min < v.y_max && v.pixels_per_m > 0))
    throw InputError(fmt::format("{}: empty view", what));
}

}  // namespace detail

}  // namespace grtc::sim
