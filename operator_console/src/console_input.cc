// The console model's keys and clicks: browsing objects, placing a target,
// the command line by keys (console_model.h).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "grtc/console/console_model.h"

namespace grtc::console {

// ---- keys ----

bool ConsoleModel::onKey(int k) {
  if (mode_ == Mode::kCommand) {
    if (k == key::kEnter || k == '\r') {
      mode_ = Mode::kBrowse;
      const std::string line = command_;
      command_.clear();
      onCommand(line);
    } else if (k == key::kEsc) {
      mode_ = Mode::kBrowse;
      command_.clear();
    } else if (k == key::kBackspace || k == 8) {
      if (command_.empty())
        mode_ = Mode::kBrowse;
      else
        command_.pop_back();
    } else if (k >= 32 && k < 127) {
      command_.push_back(static_cast<char>(k));
    } else {
      return false;
    }
    return true;
  }
  if (help_) {  // any key closes the help
    help_ = false;
    message_.clear();
    return true;
  }
  return keyBrowseOrTarget(k);
}

bool ConsoleModel::keyBrowseOrTarget(int k) {
  const double s = options_.cursor_step_m, b = options_.cursor_big_step_m;
  double dx = 0, dy = 0;  // x left->right, y bottom->top (map_view.h)
  switch (k) {
    case key::kUp: case 'k': dy = s; break;
    case key::kDown: case 'j': dy = -s; break;
    case key::kLeft: case 'h': dx = -s; break;
    case key::kRight: case 'l': dx = s; break;
    case key::kShiftUp: case 'K': dy = b; break;
    case key::kShiftDown: case 'J': dy = -b; break;
    case key::kShiftLeft: case 'H': dx = -b; break;
    case key::kShiftRight: case 'L': dx = b; break;
    default: break;
  }
  if (dx != 0 || dy != 0) {
    cursor_x_ += dx;
    cursor_y_ += dy;
    if (scene_) {  // keep the cursor near the shelf
      const auto& sh = scene_->shelf();
      cursor_x_ = std::clamp(cursor_x_, sh.x_min - 0.2, sh.x_max + 0.05);
      cursor_y_ = std::clamp(cursor_y_, sh.y_min - 0.05, sh.y_max + 0.05);
    }
    return true;
  }
  if (k >= '0' && k <= '9') return selectByDigit(k - '0'), true;
  switch (k) {
    case key::kTab: cycleSelection(); return true;
    case ':': mode_ = Mode::kCommand; command_.clear(); return true;
    case key::kEnter: case '\r':
      if (mode_ == Mode::kTarget) return sendPush(selected_, cursor_x_, cursor_y_), true;
      {
        const std::string obj = !selected_.empty() ? selected_ : objectAtCursor(cursor_x_, cursor_y_, 0.0);
        if (obj.empty()) return reject("no object selected: digits or Tab choose one"), true;
        enterTarget(obj);
      }
      return true;
    case key::kEsc:
      mode_ = Mode::kBrowse;
      selected_.clear();
      digit_buffer_ = -1;
      return say("selection aborted"), true;
    case '[': return resizeTarget(-kRadiusStepM);
    case ']': return resizeTarget(kRadiusStepM);
    case 'r': sendReach(); return true;
    case 's': showSuggestion(); return true;
    case 'a': acceptSuggestion(); return true;
    case 'e': editSuggestion(); return true;
    case 'c': cancel(); return true;
    case '!': estop(true); return true;
    case 'p': snap(fmt::format("console_{}.png", ++snap_count_)); return true;
    case 'P': snap(fmt::format("console_{}_3d.png", ++snap_count_), true); return true;
    case '?': help_ = true; return say("help: any key closes it"), true;
    case 'q': quit_ = true; return true;
    default: return false;
  }
}

void ConsoleModel::enterTarget(const std::string& object) {
  if (scene_ && scene_->objectIndex(object) == scene_->goalIndex()) {
    reject(fmt::format("'{}' is the goal object; r reaches it", object));
    return;
  }
  selected_ = object;
  mode_ = Mode::kTarget;
  say(fmt::format("{}: move the target with the arrows (HJKL 5 cm), Enter sends, Esc aborts", object));
}

void ConsoleModel::selectByDigit(int digit) {
  if (!world_) return void(reject("no world state yet"));
  auto exists = [&](int n) {
    for (const auto& name : world_->object_names)
      if (objectNumber(name) == n) return name;
    return std::string();
  };
  // Digits accumulate while they still name an object ("1" "2" -> obj_12).
  const int longer = digit_buffer_ >= 0 ? digit_buffer_ * 10 + digit : -1;
  if (longer >= 0 && !exists(longer).empty())
    digit_buffer_ = longer;
  else
    digit_buffer_ = digit;
  const std::string name = exists(digit_buffer_);
  if (name.empty()) return void(reject(fmt::format("no object number {}", digit_buffer_)));
  selected_ = name;
  mode_ = Mode::kBrowse;
  const int i = worldIndex(name);
  cursor_x_ = world_->object_poses[i][0];
  cursor_y_ = world_->object_poses[i][1];
  say(fmt::format("selected {} (Enter to choose its target)", name));
}

void ConsoleModel::cycleSelection() {
  if (!world_ || world_->object_names.empty()) return void(reject("no world state yet"));
  const auto& names = world_->object_names;
  const int n = static_cast<int>(names.size());
  int i = worldIndex(selected_);
  for (int step = 0; step < n; ++step) {
    i = (i + 1) % n;
    if (names[i] != world_->goal_object) break;
  }
  selected_ = names[i];
  digit_buffer_ = -1;
  mode_ = Mode::kBrowse;
  cursor_x_ = world_->object_poses[i][0];
  cursor_y_ = world_->object_poses[i][1];
  say(fmt::format("selected {} (Enter to choose its target)", selected_));
}

std::string ConsoleModel::objectAtCursor(double x, double y, double tolerance_m) const {
  if (!world_) return "";
  std::string best;
  double best_d = 1e9;
  for (size_t i = 0; i < world_->object_names.size(); ++i) {
    double r = 0.03;
    if (scene_) {
      const int si = scene_->objectIndex(world_->object_names[i]);
      if (si >= 0) r = scene_->objects()[si].footprint_radius_m;
    }
    const double d = std::hypot(world_->object_poses[i][0] - x, world_->object_poses[i][1] - y);
    if (d <= r + tolerance_m && d < best_d) best = world_->object_names[i], best_d = d;
  }
  return best;
}

void ConsoleModel::onClick(double x, double y, double tolerance_m) {
  if (mode_ == Mode::kCommand || help_) return;
  if (mode_ == Mode::kTarget) {
    cursor_x_ = x;
    cursor_y_ = y;
    say(fmt::format("{}: target ({:.3f}, {:.3f}); Enter sends", selected_, x, y));
    return;
  }
  const std::string obj = objectAtCursor(x, y, tolerance_m);
  if (obj.empty()) {
    cursor_x_ = x, cursor_y_ = y;
    return;
  }
  const int i = worldIndex(obj);
  cursor_x_ = world_->object_poses[i][0];
  cursor_y_ = world_->object_poses[i][1];
  enterTarget(obj);
}

}  // namespace grtc::console
