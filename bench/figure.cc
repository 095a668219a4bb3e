#include "figure.h"

#include <cairo-svg.h>
#include <cairo.h>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <regex>

#include "grtc/common/errors.h"

namespace grtc::bench {
namespace {

struct Rgb {
  double r, g, b;
};
// Matplotlib's tab10: distinct, and readable by most colour-blind readers.
constexpr Rgb kPalette[] = {{0.122, 0.467, 0.706}, {1.000, 0.498, 0.055}, {0.173, 0.627, 0.173},
                            {0.839, 0.153, 0.157}, {0.580, 0.404, 0.741}, {0.549, 0.337, 0.294},
                            {0.890, 0.467, 0.761}, {0.498, 0.498, 0.498}};
constexpr Rgb kInk{0.15, 0.15, 0.15}, kGrid{0.88, 0.88, 0.88}, kMuted{0.45, 0.45, 0.45};

Rgb approachColor(size_t i) { return kPalette[i % std::size(kPalette)]; }
Rgb lighter(Rgb c, double f) { return {c.r + (1 - c.r) * f, c.g + (1 - c.g) * f, c.b + (1 - c.b) * f}; }

// The page in points (SVG) or pixels before scaling (PNG).
constexpr double kWidth = 960, kHeight = 612;
constexpr double kLeft = 80, kRight = 24, kTop = 84;
constexpr double kSuccessHeight = 180, kPanelGap = 70, kTimeHeight = 240;

class Canvas {
 public:
  explicit Canvas(cairo_t* cr) : cr_(cr) {}
  void fillRect(double x, double y, double w, double h, Rgb c) {
    cairo_set_source_rgb(cr_, c.r, c.g, c.b);
    cairo_rectangle(cr_, x, y, w, h);
    cairo_fill(cr_);
  }
  void line(double x0, double y0, double x1, double y1, Rgb c, double width, bool dashed = false) {
    cairo_set_source_rgb(cr_, c.r, c.g, c.b);
    cairo_set_line_width(cr_, width);
    const double dash[] = {5, 4};
    cairo_set_dash(cr_, dash, dashed ? 2 : 0, 0);
    cairo_move_to(cr_, x0, y0);
    cairo_line_to(cr_, x1, y1);
    cairo_stroke(cr_);
    cairo_set_dash(cr_, dash, 0, 0);
  }
  /// Draws `s` with its anchor point (ax, ay in [0, 1] of the text's box:
  /// 0 left/top, 1 right/bottom) at (x, y), rotated by `angle` radians.
  void text(double x, double y, const std::string& s, double size, double ax, double ay, Rgb c,
            bool bold = false, double angle = 0) {
    font(size, bold);
    cairo_text_extents_t e;
    cairo_text_extents(cr_, s.c_str(), &e);
    cairo_save(cr_);
    cairo_translate(cr_, x, y);
    cairo_rotate(cr_, angle);
    cairo_set_source_rgb(cr_, c.r, c.g, c.b);
    // Vertical anchoring on the font's cap height, so labels line up whatever their letters.
    const double cap = 0.72 * size;
    cairo_move_to(cr_, -ax * e.x_advance, ay * cap);
    cairo_show_text(cr_, s.c_str());
    cairo_restore(cr_);
  }
  double textWidth(const std::string& s, double size, bool bold = false) {
    font(size, bold);
    cairo_text_extents_t e;
    cairo_text_extents(cr_, s.c_str(), &e);
    return e.x_advance;
  }

 private:
  void font(double size, bool bold) {
    cairo_select_font_face(cr_, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                           bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr_, size);
  }
  cairo_t* cr_;
};

// A round tick step giving about `ticks` intervals over [0, range].
double niceStep(double range, int ticks) {
  const double raw = range / ticks;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  return (norm < 1.5 ? 1 : norm < 3 ? 2 : norm < 7 ? 5 : 10) * mag;
}

std::string tickLabel(double v, double step) {
  return step >= 1 ? fmt::format("{:.0f}", v) : fmt::format("{:.{}f}", v, static_cast<int>(-std::floor(std::log10(step))));
}

// One panel's frame: horizontal grid and labels for [0, y_max], the y title,
// and scene labels under it. Returns the y pixel of value v.
struct Panel {
  double top, height, y_max;
  double y(double v) const { return top + height * (1 - std::clamp(v / y_max, 0.0, 1.0)); }
};

void drawAxes(Canvas& c, const Panel& p, double step, const std::string& title, const Report& rep) {
  const double x0 = kLeft, x1 = kWidth - kRight;
  for (double v = 0; v <= p.y_max + 1e-9 * p.y_max; v += step) {
    c.line(x0, p.y(v), x1, p.y(v), v == 0 ? kInk : kGrid, v == 0 ? 1.0 : 0.8);
    c.text(x0 - 6, p.y(v), tickLabel(v, step), 11, 1, 0.5, kInk);
  }
  c.text(22, p.top + p.height / 2, title, 12, 0.5, 0.5, kInk, false, -M_PI / 2);
  const double group_w = (x1 - x0) / std::max<size_t>(1, rep.scenes.size());
  for (size_t s = 0; s < rep.scenes.size(); ++s)
    c.text(x0 + (s + 0.5) * group_w, p.top + p.height + 14, shortSceneLabel(rep.scenes[s]), 11, 0.5, 0.5, kInk);
  // Several scene sets: each set's name under its scenes, a rule between sets.
  if (rep.scene_sets.size() < 2) return;
  size_t first = 0;
  for (size_t s = 1; s <= rep.scenes.size(); ++s) {
    if (s < rep.scenes.size() && rep.scene_set_of[s] == rep.scene_set_of[first]) continue;
    const std::string& name = rep.scene_sets[rep.scene_set_of[first]];
    c.text(x0 + 0.5 * (first + s) * group_w, p.top + p.height + 29, name.empty() ? "(no set)" : name, 11, 0.5, 0.5,
           kMuted, true);
    if (s < rep.scenes.size()) c.line(x0 + s * group_w, p.top, x0 + s * group_w, p.top + p.height + 34, kMuted, 1.0);
    first = s;
  }
}

// The x extent of approach a's bar in scene s's group.
std::pair<double, double> barSpan(const Report& rep, size_t s, size_t a) {
  const double x0 = kLeft, x1 = kWidth - kRight;
  const double group_w = (x1 - x0) / std::max<size_t>(1, rep.scenes.size());
  const double n = static_cast<double>(std::max<size_t>(1, rep.approaches.size()));
  const double bar_w = std::min(0.8 * group_w / n, 42.0);  // few scenes: bars, not walls
  const double left = x0 + (s + 0.5) * group_w - n * bar_w / 2 + a * bar_w;
  return {left, bar_w};
}

// "grtc-scripted:/a/b/actions/" -> "grtc-scripted:actions": the legend has one line.
std::string legendLabel(const std::string& approach) {
  const size_t colon = approach.find(':');
  if (colon == std::string::npos) return approach;
  std::string arg = approach.substr(colon + 1);
  while (arg.size() > 1 && arg.back() == '/') arg.pop_back();
  const size_t slash = arg.rfind('/');
  return approach.substr(0, colon + 1) + (slash == std::string::npos ? arg : arg.substr(slash + 1));
}

std::string runsSubtitle(const Report& rep) {
  int lo = 1 << 30, hi = 0;
  for (const auto& row : rep.per_scene)
    for (const GroupStats& g : row)
      if (g.runs > 0) lo = std::min(lo, g.runs), hi = std::max(hi, g.runs);
  const std::string runs = lo == hi ? fmt::format("{}", lo) : fmt::format("{} to {}", lo, hi);
  return fmt::format("{} runs per scene and approach; times: mean over all runs, a failure counted at its time "
                     "limit; error bars: 95 % CI (Student t), clipped to [0, limit]",
                     runs);
}

void draw(cairo_t* cr, const Report& rep) {
  Canvas c(cr);
  c.fillRect(0, 0, kWidth, kHeight, {1, 1, 1});
  c.text(kLeft - 56, 22, "Success rate and planning time per scene", 16, 0, 0.5, kInk, true);
  c.text(kLeft - 56, 42, runsSubtitle(rep), 10.5, 0, 0.5, kMuted);

  // Legend: one swatch per approach, the light shade if any bar has one, the
  // time limit's dashes; a smaller font if that does not fit on one line.
  bool any_guidance = false;
  for (const GroupStats& g : rep.overall) any_guidance |= g.guidance_all.n > 0 && g.guidance_all.mean > 0;
  std::vector<std::string> limits;
  for (double l : rep.time_limits_s) limits.push_back(fmt::format("{}", l));
  const std::string limit_text = fmt::format("time limit{} ({} s)", limits.size() > 1 ? "s" : "",
                                             fmt::join(limits, ", "));
  const std::string shade_text = "dark: planning, light: guidance";
  auto legendWidth = [&](double size) {
    double w = 0;
    for (const std::string& name : rep.approaches) w += 19 + c.textWidth(legendLabel(name), size) + 20;
    if (any_guidance) w += 19 + c.textWidth(shade_text, size) + 20;
    return w + 25 + c.textWidth(limit_text, size);
  };
  double font = 12;
  while (font > 7 && legendWidth(font) > kWidth - kRight - kLeft) font -= 0.5;
  double lx = kLeft;
  const double ly = 64;
  for (size_t a = 0; a < rep.approaches.size(); ++a) {
    c.fillRect(lx, ly - 6, 14, 12, approachColor(a));
    c.text(lx + 19, ly, legendLabel(rep.approaches[a]), font, 0, 0.5, kInk);
    lx += 19 + c.textWidth(legendLabel(rep.approaches[a]), font) + 20;
  }
  if (any_guidance) {
    c.fillRect(lx, ly - 6, 7, 12, approachColor(0));
    c.fillRect(lx + 7, ly - 6, 7, 12, lighter(approachColor(0), 0.6));
    c.text(lx + 19, ly, shade_text, font, 0, 0.5, kMuted);
    lx += 19 + c.textWidth(shade_text, font) + 20;
  }
  c.line(lx, ly, lx + 20, ly, kMuted, 1.0, true);
  c.text(lx + 25, ly, limit_text, font, 0, 0.5, kMuted);

  // Top: success rate.
  const Panel success{kTop, kSuccessHeight, 100};
  drawAxes(c, success, 20, "success rate (%)", rep);
  for (size_t s = 0; s < rep.scenes.size(); ++s)
    for (size_t a = 0; a < rep.approaches.size(); ++a) {
      const GroupStats& g = rep.per_scene[s][a];
      if (g.runs == 0) continue;
      const auto [x, w] = barSpan(rep, s, a);
      // A 0 % bar gets a sliver, so "measured: none" differs from "not run".
      const double top = std::min(success.y(g.successPercent()), success.y(0) - 1.5);
      c.fillRect(x + 0.5, top, w - 1, success.y(0) - top, approachColor(a));
    }

  // Bottom: mean planning time with CI, the time limits dashed. A mean over
  // all runs cannot leave [0, limit], so neither do the drawn error bars (the
  // tables give the interval unclipped).
  double y_max = 0;
  for (double limit : rep.time_limits_s) y_max = std::max(y_max, limit);
  for (const auto& row : rep.per_scene)
    for (const GroupStats& g : row)
      if (g.runs > 0) y_max = std::max(y_max, g.time_all.mean);
  y_max = std::max(1.04 * y_max, 1e-3);  // headroom above the limit line
  const Panel time{kTop + kSuccessHeight + kPanelGap, kTimeHeight, y_max};
  drawAxes(c, time, niceStep(y_max, 5), "mean planning time (s)", rep);
  for (double limit : rep.time_limits_s)
    c.line(kLeft, time.y(limit), kWidth - kRight, time.y(limit), kMuted, 1.0, true);
  for (size_t s = 0; s < rep.scenes.size(); ++s)
    for (size_t a = 0; a < rep.approaches.size(); ++a) {
      const GroupStats& g = rep.per_scene[s][a];
      if (g.runs == 0) continue;
      const auto [x, w] = barSpan(rep, s, a);
      const double mean = g.time_all.mean;
      const double guidance = std::min(mean, g.guidance_all.mean);
      c.fillRect(x + 0.5, time.y(mean - guidance), w - 1, time.y(0) - time.y(mean - guidance), approachColor(a));
      if (guidance > 0)
        c.fillRect(x + 0.5, time.y(mean), w - 1, time.y(mean - guidance) - time.y(mean),
                   lighter(approachColor(a), 0.6));
      if (!std::isnan(g.time_all.ci95) && g.time_all.ci95 > 0) {
        const double cx = x + w / 2, cap = std::clamp(0.25 * w, 2.0, 6.0);
        const double lo = time.y(std::max(0.0, mean - g.time_all.ci95));
        const double hi = time.y(std::min(g.time_limit_s, mean + g.time_all.ci95));
        c.line(cx, lo, cx, hi, kInk, 1.1);
        c.line(cx - cap, lo, cx + cap, lo, kInk, 1.1);
        c.line(cx - cap, hi, cx + cap, hi, kInk, 1.1);
      }
    }
}

void check(cairo_status_t status, const std::string& path) {
  if (status != CAIRO_STATUS_SUCCESS)
    throw InputError(fmt::format("{}: cannot write the figure: {}", path, cairo_status_to_string(status)));
}

}  // namespace

std::string shortSceneLabel(const std::string& scene) {
  // The set is drawn under the labels, so "bench_real/scene_04" is "S4" too.
  const std::string stem = scene.substr(scene.rfind('/') + 1);
  static const std::regex numbered("scene_0*([0-9]+)");
  std::smatch m;
  return std::regex_match(stem, m, numbered) ? fmt::format("S{}", m[1].str()) : stem;
}

void writeFigure(const Report& report, const std::string& svg_path, const std::string& png_path) {
  cairo_surface_t* svg = cairo_svg_surface_create(svg_path.c_str(), kWidth, kHeight);
  cairo_t* cr = cairo_create(svg);
  draw(cr, report);
  cairo_destroy(cr);
  cairo_surface_finish(svg);
  const cairo_status_t svg_status = cairo_surface_status(svg);
  cairo_surface_destroy(svg);
  check(svg_status, svg_path);

  constexpr double kPngScale = 1.5;  // 1440 x 960 px: sharp on a screen, small on disk
  cairo_surface_t* png = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, static_cast<int>(kWidth * kPngScale),
                                                    static_cast<int>(kHeight * kPngScale));
  cr = cairo_create(png);
  cairo_scale(cr, kPngScale, kPngScale);
  draw(cr, report);
  cairo_destroy(cr);
  const cairo_status_t png_status = cairo_surface_write_to_png(png, png_path.c_str());
  cairo_surface_destroy(png);
  check(png_status, png_path);
}

}  // namespace grtc::bench
