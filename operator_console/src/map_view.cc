#include "grtc/console/map_view.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "grtc/messaging/validate.h"

namespace grtc::console {
namespace {

constexpr double kWallM = 0.03;      // drawn wall thickness beyond the interior
constexpr double kFrontM = 0.22;     // room in front of the shelf for the gripper

class Canvas {
 public:
  Canvas(int cols, int rows) : cols_(cols), rows_(rows) {
    screen_.lines.assign(rows, std::string(cols, ' '));
    screen_.attrs.assign(rows, std::vector<CellAttr>(cols, CellAttr::kNone));
  }
  bool inside(int c, int r) const { return c >= 0 && c < cols_ && r >= 0 && r < rows_; }
  void put(int c, int r, char ch, CellAttr a) {
    if (!inside(c, r)) return;
    screen_.lines[r][c] = ch;
    screen_.attrs[r][c] = a;
  }
  char at(int c, int r) const { return inside(c, r) ? screen_.lines[r][c] : '\0'; }
  void attr(int c, int r, CellAttr a) {
    if (inside(c, r)) screen_.attrs[r][c] = a;
  }
  /// Status text holds strings from the wire: escaped here, where every line reaches the screen.
  void text(int r, const std::string& raw, CellAttr a = CellAttr::kStatus) {
    if (r < 0 || r >= rows_) return;
    const std::string s = msg::printable(raw);
    for (int c = 0; c < cols_ && c < static_cast<int>(s.size()); ++c) put(c, r, s[c], a);
  }
  Screen take() { return std::move(screen_); }

 private:
  int cols_, rows_;
  Screen screen_;
};

std::string shortRequest(const std::string& request_id) {
  const auto slash = request_id.find('/');
  return slash == std::string::npos ? request_id : request_id.substr(slash + 1);
}

std::string shortWorker(const std::string& worker_id) {
  const auto dash = worker_id.rfind('-');
  if (dash == std::string::npos) return worker_id;
  std::string w = worker_id.substr(dash);  // "-1234" -> "w1234"
  w[0] = 'w';
  return w;
}

void drawStatus(const ConsoleModel& m, Canvas& cv, int top, int cols) {
  const auto& st = m.status();
  if (st) {
    cv.text(top, fmt::format("session {}  {}  ({})  action {}: {}", st->session_id, st->state, st->source,
                             st->action_index, st->action));
    cv.text(top + 1, fmt::format("phase {:.1f}/{:.1f} s  session {:.1f}/{:.1f} s  actions {}/{} ok  guidance {:.1f} s",
                                 st->phase_elapsed_s, st->phase_budget_s, st->session_elapsed_s, st->session_budget_s,
                                 st->successful_actions, st->proposed_actions, st->guidance_time_s));
    std::string w = "workers:";
    if (st->num_active == 0) w += " idle";
    for (int i = 0; i < st->num_active && i < static_cast<int>(st->active_requests.size()); ++i)
      w += fmt::format(" {}@{}", shortRequest(st->active_requests[i]),
                       i < static_cast<int>(st->active_workers.size()) ? shortWorker(st->active_workers[i]) : "?");
    cv.text(top + 2, w);
  } else {
    cv.text(top, m.sessionId().empty() ? "no session status yet" : "session " + m.sessionId() + ": no status yet");
  }
  std::string msg = m.message();
  if (st && st->state == "failed" && !st->failure_reason.empty()) msg = "FAILED: " + st->failure_reason + "  " + msg;
  if (m.world()) msg += fmt::format("  [state {}{}]", m.world()->state_id,
                                    m.world()->violation.empty() ? "" : " " + m.world()->violation);
  const double now = m.now();
  cv.text(top + 3, m.robotLine(now, static_cast<size_t>(cols)), m.robotAlert(now) ? CellAttr::kAlert : CellAttr::kStatus);
  if (const std::optional<ChangeReport> change = m.lastChange()) {
    const bool alarming = change->goal.distance_m() > kMovedM || (!change->pushed.empty() && !change->pushed_inside);
    cv.text(top + 4, "changed: " + changeLine(*change), alarming ? CellAttr::kAlert : CellAttr::kStatus);
  } else {
    cv.text(top + 4, "changed: (after the next action: where things went)", CellAttr::kStatus);
  }
  cv.text(top + 5, "> " + msg);
  std::string input;
  switch (m.mode()) {
    case ConsoleModel::Mode::kCommand: input = ":" + m.commandLine() + "_"; break;
    case ConsoleModel::Mode::kTarget:
      input = fmt::format("{} -> ({:.3f}, {:.3f}) disc r {:.2f} m  Enter send  Esc abort  arrows/HJKL move  [ ] radius",
                          m.selected(), m.cursorX(), m.cursorY(), m.targetRadius());
      break;
    case ConsoleModel::Mode::kBrowse:
      input = fmt::format("cursor ({:.3f}, {:.3f}) disc r {:.2f} m  ? help  : command  0-9/Tab select  Enter choose  "
                          "r reach  s suggest  c cancel  q quit",
                          m.cursorX(), m.cursorY(), m.targetRadius());
      break;
  }
  cv.text(top + 6, input, m.mode() == ConsoleModel::Mode::kBrowse ? CellAttr::kStatus : CellAttr::kCursor);
}

}  // namespace

void MapGeometry::toCell(double x, double y, int& col, int& row) const {
  col = left + static_cast<int>(std::floor((x - x_min) / m_per_col));
  row = top + static_cast<int>(std::floor((y_max - y) / m_per_row));
}

void MapGeometry::toWorld(int col, int row, double& x, double& y) const {
  x = x_min + (col - left + 0.5) * m_per_col;
  y = y_max - (row - top + 0.5) * m_per_row;
}

MapGeometry mapGeometry(const ConsoleModel& model, int cols, int rows) {
  MapGeometry g;
  const sim::Scene* scene = model.scene();
  const int map_rows = rows - kStatusRows;
  if (!scene || cols < 4 || map_rows < 2) return g;
  const auto& s = scene->shelf();
  const double vx0 = s.x_min - kFrontM, vx1 = s.x_max + kWallM;
  const double vy0 = s.y_min - kWallM, vy1 = s.y_max + kWallM;
  g.cols = cols;
  g.rows = map_rows;
  g.m_per_col = std::max((vx1 - vx0) / cols, (vy1 - vy0) / (2.0 * map_rows));
  g.m_per_row = 2.0 * g.m_per_col;
  g.x_min = vx0 - 0.5 * (cols * g.m_per_col - (vx1 - vx0));
  g.y_max = vy1 + 0.5 * (map_rows * g.m_per_row - (vy1 - vy0));
  return g;
}

Screen renderScreen(const ConsoleModel& m, int cols, int rows) {
  cols = std::max(cols, 1);
  rows = std::max(rows, 1);
  Canvas cv(cols, rows);
  const int status_top = std::max(0, rows - kStatusRows);
  drawStatus(m, cv, status_top, cols);
  if (m.helpShown()) {
    const auto help = m.helpLines();
    for (int r = 0; r < status_top && r < static_cast<int>(help.size()); ++r) cv.text(r, help[r], CellAttr::kNone);
    return cv.take();
  }
  const MapGeometry g = mapGeometry(m, cols, rows);
  if (!g.valid() || !m.world()) {
    cv.text(0, !m.scene() ? "waiting for the scene (GRTC_SCENE)..." : !m.world() ? "waiting for a world state..."
                                                                              : "terminal too small for the map",
            CellAttr::kNone);
    return cv.take();
  }
  const auto& ws = *m.world();
  const auto& shelf = m.scene()->shelf();
  auto cell = [&](double x, double y, int& c, int& r) {
    g.toCell(x, y, c, r);
    if (r >= g.top + g.rows) r = -1;  // keep off the status area
  };
  auto plot = [&](double x, double y, char ch, CellAttr a, bool over = true) {
    int c, r;
    cell(x, y, c, r);
    if (r < 0) return;
    if (over || cv.at(c, r) == ' ') cv.put(c, r, ch, a);
  };
  auto line = [&](double x0, double y0, double x1, double y1, char ch, CellAttr a, bool over) {
    const int n = 2 + static_cast<int>(std::hypot((x1 - x0) / g.m_per_col, (y1 - y0) / g.m_per_row) * 2);
    for (int i = 0; i <= n; ++i) {
      const double t = static_cast<double>(i) / n;
      plot(x0 + t * (x1 - x0), y0 + t * (y1 - y0), ch, a, over);
    }
  };

  // Walls: back (x max) and sides; the open side faces -x.
  const double wx = shelf.x_max + 0.5 * kWallM, wyl = shelf.y_min - 0.5 * kWallM, wyh = shelf.y_max + 0.5 * kWallM;
  line(shelf.x_min, wyh, wx, wyh, '#', CellAttr::kWall, true);
  line(shelf.x_min, wyl, wx, wyl, '#', CellAttr::kWall, true);
  line(wx, wyl, wx, wyh, '#', CellAttr::kWall, true);

  // The robot: arm from the gripper back towards the base, fingers, reference point.
  const double gx = ws.gripper_pose[0], gy = ws.gripper_pose[1], yaw = ws.gripper_pose[2];
  const double ux = std::cos(yaw), uy = std::sin(yaw), vx = -uy, vy = ux;
  const auto& grip = m.scene()->gripper();
  const double back = grip.palm_x_m;
  line(gx + back * ux, gy + back * uy, ws.robot_pose[0], ws.robot_pose[1], '-', CellAttr::kGripper, false);
  {  // the base outline, when in view (about 0.5 x 0.5 m around its origin)
    const double bx = ws.robot_pose[0], by = ws.robot_pose[1], h = 0.25;
    line(bx - h, by - h, bx + h, by - h, '-', CellAttr::kGripper, false);
    line(bx - h, by + h, bx + h, by + h, '-', CellAttr::kGripper, false);
    line(bx - h, by - h, bx - h, by + h, '|', CellAttr::kGripper, false);
    line(bx + h, by - h, bx + h, by + h, '|', CellAttr::kGripper, false);
  }
  for (double side : {-1.0, 1.0}) {
    const double ox = side * (grip.inner_half_gap_m + 0.005) * vx, oy = side * (grip.inner_half_gap_m + 0.005) * vy;
    line(gx + ox + back * ux, gy + oy + back * uy, gx + ox + grip.tip_x_m * ux, gy + oy + grip.tip_x_m * uy, '=',
         CellAttr::kGripper, true);
  }
  plot(gx, gy, '@', CellAttr::kGripper);

  // The target disc while choosing.
  const bool choosing = m.mode() == ConsoleModel::Mode::kTarget;
  if (choosing) {
    const double r = m.targetRadius();
    for (int k = 0; k < 48; ++k) {
      const double a = 2 * M_PI * k / 48;
      plot(m.cursorX() + r * std::cos(a), m.cursorY() + r * std::sin(a), 'o', CellAttr::kDisc, false);
    }
  }

  // Where the last action's moved objects were: dimmed, under everything else.
  if (const std::optional<ChangeReport> change = m.lastChange())
    for (const ObjectMove& mv : change->moved) {
      const bool goal = mv.name == ws.goal_object;
      plot(mv.from_x, mv.from_y, goal ? 'g' : '.', goal ? CellAttr::kAlert : CellAttr::kDim, false);
    }

  // Objects: labels that never overlap (the nearest free cells).
  std::vector<std::vector<bool>> taken(rows, std::vector<bool>(cols, false));
  const std::string sugg_obj = m.suggestionShown() && m.suggestion()->kind == grtc_msgs::action_t::KIND_PUSH
                                   ? m.suggestion()->object
                                   : std::string();
  for (size_t i = 0; i < ws.object_names.size(); ++i) {
    const std::string& name = ws.object_names[i];
    const bool goal = name == ws.goal_object;
    const int n = ConsoleModel::objectNumber(name);
    std::string label = n >= 0 ? std::to_string(n) : name.substr(0, 3);
    if (goal) label.insert(label.begin(), 'G');
    const CellAttr a = name == m.selected() ? CellAttr::kSelected
                       : goal               ? CellAttr::kGoal
                       : name == sugg_obj   ? CellAttr::kSuggestion
                                            : CellAttr::kObject;
    int c0, r0;
    cell(ws.object_poses[i][0], ws.object_poses[i][1], c0, r0);
    if (r0 < 0) r0 = g.top + g.rows - 1;
    c0 = std::clamp(c0 - (static_cast<int>(label.size()) - 1) / 2, 0, std::max(0, cols - static_cast<int>(label.size())));
    r0 = std::clamp(r0, g.top, g.top + g.rows - 1);
    bool placed = false;
    for (int d = 0; d <= 4 && !placed; ++d) {
      for (int dr = -d; dr <= d && !placed; ++dr) {
        for (int dc = -2 * d; dc <= 2 * d && !placed; ++dc) {
          if (std::max(std::abs(dr), (std::abs(dc) + 1) / 2) != d) continue;  // the ring at distance d only
          const int c = c0 + dc, r = r0 + dr;
          if (r < g.top || r >= g.top + g.rows || c < 0 || c + static_cast<int>(label.size()) > cols) continue;
          bool free = true;
          for (size_t k = 0; k < label.size(); ++k) free = free && !taken[r][c + k];
          if (!free) continue;
          for (size_t k = 0; k < label.size(); ++k) {
            cv.put(c + static_cast<int>(k), r, label[k], a);
            taken[r][c + k] = true;
          }
          placed = true;
        }
      }
    }
  }

  // The shown suggestion's target, and the cursor (over blanks; else only its attribute).
  if (m.suggestionShown() && m.suggestion()->kind == grtc_msgs::action_t::KIND_PUSH)
    plot(m.suggestion()->target_x, m.suggestion()->target_y, 'S', CellAttr::kSuggestion, false);
  if (choosing || m.mode() == ConsoleModel::Mode::kBrowse) {
    int c, r;
    cell(m.cursorX(), m.cursorY(), c, r);
    if (r >= 0 && cv.inside(c, r)) {
      if (cv.at(c, r) == ' ' || cv.at(c, r) == 'o')
        cv.put(c, r, '+', CellAttr::kCursor);
      else
        cv.attr(c, r, CellAttr::kCursor);
    }
  }
  return cv.take();
}

}  // namespace grtc::console
