#include "grtc/console/console_model.h"

#include <fmt/format.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "grtc/common/errors.h"
#include "grtc/messaging/convert.h"
#include "grtc/planner/actions.h"
#include "grtc/planner/push_problem.h"
#include "grtc/render3d/view3d.h"
#include "grtc/sim/scene_render.h"
#include "grtc/sim/world.h"

namespace grtc::console {
namespace {

double steadySeconds() { return secondsOf(systemClock()); }

std::vector<std::string> words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> w;
  for (std::string s; in >> s;) w.push_back(s);
  return w;
}

/// A finite number and nothing else, or nullopt.
std::optional<double> number(const std::string& s) {
  try {
    size_t used = 0;
    const double v = std::stod(s, &used);
    if (used != s.size() || !std::isfinite(v)) return std::nullopt;
    return v;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

std::string describeAction(const grtc_msgs::action_t& a) {
  if (a.kind == grtc_msgs::action_t::KIND_REACH) return "reach the goal";
  return fmt::format("push {} to ({:.3f}, {:.3f}) within {:.2f} m", a.object, a.target_x, a.target_y, a.target_radius);
}

/// One piece of a status line. When the line is too wide, fields go in order
/// of `keep` (lowest first); 0 is never dropped.
struct LineField {
  std::string text;
  int keep = 0;
  const char* gap = "  ";  ///< before this field
};

std::string joined(const std::vector<LineField>& fields) {
  std::string line;
  for (const auto& f : fields) line += (line.empty() ? "" : f.gap) + f.text;
  return line;
}

/// Whole fields dropped rather than one cut in the middle; only a line whose
/// essential fields do not fit is cut, with "..." so it does not look complete.
std::string fitLine(std::vector<LineField> fields, size_t max_cols) {
  std::string line = joined(fields);
  while (line.size() > max_cols) {
    auto drop = fields.end();  // the least important; of equals the later one
    for (auto it = fields.begin(); it != fields.end(); ++it)
      if (it->keep > 0 && (drop == fields.end() || it->keep <= drop->keep)) drop = it;
    if (drop == fields.end()) break;
    fields.erase(drop);
    line = joined(fields);
  }
  if (line.size() > max_cols) line = max_cols > 3 ? line.substr(0, max_cols - 3) + "..." : line.substr(0, max_cols);
  return line;
}

/// "s1/e3" -> "e3" for session s1: the coordinator's exec ids repeat the
/// session, which the line says once.
std::string withoutSession(const std::string& id, const std::string& session) {
  if (session.empty() || id.rfind(session + "/", 0) != 0) return id;
  return id.substr(session.size() + 1);
}

/// 0 for what would print as "-0.00".
double forDisplay(double v, double resolution) { return std::abs(v) < 0.5 * resolution ? 0.0 : v; }

const char* bridgeStateName(int8_t state) {
  using B = grtc_msgs::bridge_status_t;
  switch (state) {
    case B::STATE_IDLE: return "IDLE";
    case B::STATE_EXECUTING: return "EXECUTING";
    case B::STATE_ESTOP: return "E-STOP LATCHED";
    default: return "?";  // validate.cc lets no other state through
  }
}

}  // namespace

ConsoleModel::ConsoleModel(ActionSink on_action, CancelSink on_cancel, ConsoleOptions options, NowFn now)
    : on_action_(std::move(on_action)),
      on_cancel_(std::move(on_cancel)),
      options_(std::move(options)),
      now_(now ? std::move(now) : NowFn(steadySeconds)) {
  message_ = "waiting for the scene and world state (? for help)";
  target_radius_m_ = std::clamp(options_.target_radius_m, kMinTargetRadiusM, kMaxTargetRadiusM);
}

// ---- from the bus ----

void ConsoleModel::onScene(const grtc_msgs::scene_t& m) {
  if (scene_ && m.scene_id == scene_id_) return;
  try {
    setScene(sim::Scene::loadString(m.mjcf, m.name.empty() ? "scene" : m.name), m.scene_id);
  } catch (const InputError& e) {
    say(fmt::format("scene '{}' does not load: {}", m.name, e.what()));
  }
}

void ConsoleModel::setScene(std::shared_ptr<const sim::Scene> scene, const std::string& scene_id) {
  scene_ = std::move(scene);
  scene_id_ = scene_id;
  if (world_ && world_->scene_id != scene_id_) world_.reset();
  const auto& s = scene_->shelf();
  cursor_x_ = 0.5 * (s.x_min + s.x_max);
  cursor_y_ = 0.5 * (s.y_min + s.y_max);
  mode_ = Mode::kBrowse;
  selected_.clear();
}

void ConsoleModel::onWorldState(const grtc_msgs::world_state_t& m) {
  if (!scene_id_.empty() && m.scene_id != scene_id_) return;  // a state of another scene
  const bool first = !world_;
  world_ = m;
  if (first && scene_) message_ = "ready: 0-9/Tab select an object, r reach, : command, ? help";
  if (!selected_.empty() && worldIndex(selected_) < 0) {
    selected_.clear();
    mode_ = Mode::kBrowse;
  }
}

void ConsoleModel::onSessionStatus(const grtc_msgs::session_status_t& m) {
  if (!options_.session_id.empty() && m.session_id != options_.session_id) return;
  if (status_ && status_->session_id != m.session_id) {  // a new session: forget the old one's suggestion
    suggestion_.reset();
    suggestion_shown_ = false;
  }
  status_ = m;
  if (m.state == "guidance") {
    const std::string key = fmt::format("{}/{}", m.session_id, m.action_index);
    if (key != guidance_key_) {
      guidance_key_ = key;
      guidance_t0_ = now();
    }
  }
}

void ConsoleModel::onSuggestion(const grtc_msgs::action_t& m) {
  const std::string session = sessionId();
  if (!session.empty() && !m.session_id.empty() && m.session_id != session) return;
  suggestion_ = m;
}

void ConsoleModel::onActionOutcome(const grtc_msgs::action_outcome_t& m) {
  const std::string session = sessionId();
  if (!session.empty() && m.session_id != session) return;
  last_outcome_ = fmt::format("action {} ({}): {}", m.action_index, m.action,
                              m.success ? "done" : fmt::format("failed in {}: {}", m.failed_phase, m.reason));
  // A failure needs the operator's next move: say it where they look.
  message_ = m.success ? last_outcome_ : last_outcome_ + "; give another action";
  if (sent_world_ && m.object == sent_action_.object) sent_outcome_ = true;
}

std::optional<ChangeReport> ConsoleModel::lastChange() const {
  if (!sent_world_ || !sent_outcome_ || !world_ || world_->state_id <= sent_world_->state_id) return std::nullopt;
  const bool push = sent_action_.kind == grtc_msgs::action_t::KIND_PUSH;
  return changeReport(*sent_world_, *world_, describeAction(sent_action_), push ? sent_action_.object : "",
                      sent_action_.target_x, sent_action_.target_y, sent_action_.target_radius);
}

void ConsoleModel::onBridgeStatus(const grtc_msgs::bridge_status_t& m) {
  bridge_ = m;
  bridge_received_s_ = now();  // the bridge's clock may be another machine's
}

std::string ConsoleModel::robotLine(double now_s, size_t max_cols) const {
  using B = grtc_msgs::bridge_status_t;
  if (!bridge_) return fitLine({{"robot: no bridge"}}, max_cols);
  const B& b = *bridge_;
  const double age_s = now_s - bridge_received_s_;
  if (age_s > kBridgeSilentS)
    return fitLine({{fmt::format("robot: bridge silent {:.0f} s", age_s)},
                    {fmt::format("(last seen: {} {})", b.backend, bridgeStateName(b.state)), 1, " "}},
                   max_cols);
  // Order of what survives a narrow terminal: the state, whose robot it is,
  // the execution's progress and health, then the counters.
  std::vector<LineField> fields = {{"robot: " + b.backend}, {bridgeStateName(b.state)}};
  if (b.state == B::STATE_ESTOP) fields.push_back({"(':estop reset' releases it)", 10, " "});
  const std::string followed = sessionId();
  if (!b.session_id.empty() && !followed.empty() && b.session_id != followed)
    fields.push_back({"other session " + b.session_id, 70});
  if (!b.exec_id.empty()) {
    fields.push_back(
        {fmt::format("exec {} {}/{}", withoutSession(b.exec_id, b.session_id), b.controls_done, b.controls_total), 60});
    fields.push_back({fmt::format("twist ({:.2f}, {:.2f}, {:.2f})", forDisplay(b.twist[0], 0.01),
                                  forDisplay(b.twist[1], 0.01), forDisplay(b.twist[2], 0.01)),
                      45});
    fields.push_back({fmt::format("dev {:.3f} m", b.deviation_m), 50});
  }
  fields.push_back({fmt::format("executed {} refused {}", b.executed, b.refused), 40});
  if (!b.last_refusal.empty())
    fields.push_back({fmt::format("(last: {})", withoutSession(b.last_refusal, b.session_id)), 30, " "});
  return fitLine(std::move(fields), max_cols);
}

bool ConsoleModel::robotAlert(double now_s) const {
  if (!bridge_) return false;  // no bridge at all is a setup without a robot, not an alarm
  return now_s - bridge_received_s_ > kBridgeSilentS || bridge_->state == grtc_msgs::bridge_status_t::STATE_ESTOP;
}

std::string ConsoleModel::sessionId() const {
  if (!options_.session_id.empty()) return options_.session_id;
  return status_ ? status_->session_id : std::string();
}

bool ConsoleModel::awaitingGuidance() const {
  if (!status_ || status_->state != "guidance") return false;
  return sent_key_ != fmt::format("{}/{}", status_->session_id, status_->action_index);
}

int ConsoleModel::objectNumber(const std::string& name) {
  size_t end = name.size(), begin = end;
  while (begin > 0 && std::isdigit(static_cast<unsigned char>(name[begin - 1]))) --begin;
  if (begin == end || end - begin > 6) return -1;
  return std::stoi(name.substr(begin));
}

int ConsoleModel::worldIndex(const std::string& name) const {
  if (!world_) return -1;
  for (size_t i = 0; i < world_->object_names.size(); ++i)
    if (world_->object_names[i] == name) return static_cast<int>(i);
  return -1;
}

// ---- sending ----

bool ConsoleModel::reject(const std::string& why) {
  message_ = "rejected: " + why;
  return false;
}

bool ConsoleModel::say(const std::string& what) {
  message_ = what;
  return true;
}

bool ConsoleModel::send(grtc_msgs::action_t a) {
  a.session_id = sessionId();
  a.action_id = ++action_id_;
  a.guidance_s = guidance_t0_ >= 0 && status_ && guidance_key_ == fmt::format("{}/{}", status_->session_id,
                                                                                 status_->action_index)
                     ? std::max(0.0, now() - guidance_t0_)
                     : 0.0;
  if (status_) sent_key_ = fmt::format("{}/{}", status_->session_id, status_->action_index);
  sent_world_ = world_;
  sent_action_ = a;
  sent_outcome_ = false;
  if (on_action_) on_action_(a);
  mode_ = Mode::kBrowse;
  selected_.clear();
  return say(fmt::format("sent action {}: {} (guidance {:.1f} s)", a.action_id, describeAction(a), a.guidance_s));
}

bool ConsoleModel::sendPush(const std::string& object, double x, double y, std::optional<double> radius_m) {
  if (!scene_ || !world_) return reject("no scene or world state yet");
  const double radius = radius_m.value_or(target_radius_m_);
  try {
    planner::validateAction(*scene_, planner::HighLevelAction::push(object, x, y, radius));
  } catch (const InputError& e) {
    return reject(e.what());
  }
  // The approach problem's own check, before anything is planned: a push no
  // approaching state can start is refused with the reason, in words.
  try {
    sim::World world(scene_);
    world.restore(msg::snapshotOf(*world_, *scene_));
    const auto& objects = scene_->objects();
    const auto it = std::find_if(objects.begin(), objects.end(), [&](const auto& o) { return o.name == object; });
    if (it != objects.end()) {
      const std::string why = planner::whyNoApproach(world, static_cast<int>(it - objects.begin()), x, y);
      if (!why.empty()) return reject(fmt::format("{} cannot be approached for that target: {}", object, why));
    }
  } catch (const InputError&) {
    // A world state that does not fit the scene: the session's own checks say so.
  }
  grtc_msgs::action_t a{};
  a.kind = grtc_msgs::action_t::KIND_PUSH;
  a.object = object;
  a.target_x = x;
  a.target_y = y;
  a.target_radius = radius;
  return send(a);
}

bool ConsoleModel::resizeTarget(double delta_m) {
  // Rounded to the step so that repeated presses land on whole centimetres.
  const double r = std::round((target_radius_m_ + delta_m) / kRadiusStepM) * kRadiusStepM;
  target_radius_m_ = std::clamp(r, kMinTargetRadiusM, kMaxTargetRadiusM);
  const bool at_bound = target_radius_m_ != r;
  return say(fmt::format("target disc radius {:.2f} m{}", target_radius_m_,
                         at_bound ? fmt::format(" (limits {:.2f}..{:.2f} m)", kMinTargetRadiusM, kMaxTargetRadiusM)
                                  : ""));
}

bool ConsoleModel::sendReach() {
  if (!scene_ || !world_) return reject("no scene or world state yet");
  grtc_msgs::action_t a{};
  a.kind = grtc_msgs::action_t::KIND_REACH;
  return send(a);
}

bool ConsoleModel::cancel() {
  const std::string session = sessionId();
  if (session.empty()) return reject("no session to cancel");
  if (on_cancel_) on_cancel_(session);
  mode_ = Mode::kBrowse;
  selected_.clear();
  return say("cancel requested for session " + session);
}

bool ConsoleModel::estop(bool engage) {
  if (!on_estop_) return reject("no e-stop here");
  on_estop_(engage);
  return say(engage ? "E-STOP ENGAGED: the robot halts; ':estop reset' releases it" : "e-stop reset sent");
}

bool ConsoleModel::showSuggestion() {
  if (!suggestion_) return reject("no suggestion from the coordinator (yet)");
  suggestion_shown_ = true;
  const std::string why = suggestion_->reason.empty() ? "" : " because " + suggestion_->reason;
  return say("suggestion: " + describeAction(*suggestion_) + why + " (a accepts, e edits)");
}

bool ConsoleModel::acceptSuggestion() {
  if (!suggestionShown()) return reject(suggestion_ ? "show the suggestion first (s)" : "no suggestion to accept");
  const grtc_msgs::action_t s = *suggestion_;
  suggestion_shown_ = false;
  if (s.kind == grtc_msgs::action_t::KIND_REACH) return sendReach();
  // As suggested, with the session's disc its target was chosen for; 'e' puts it under the operator's.
  return sendPush(s.object, s.target_x, s.target_y, s.target_radius);
}

// Mixed initiative: the suggestion's object chosen and the cursor at its
// target; the operator moves it and sends it with Enter like any push.
bool ConsoleModel::editSuggestion() {
  if (!suggestionShown()) return reject(suggestion_ ? "show the suggestion first (s)" : "no suggestion to edit");
  if (suggestion_->kind != grtc_msgs::action_t::KIND_PUSH) return reject("the suggestion is to reach: press r");
  enterTarget(suggestion_->object);
  if (mode_ != Mode::kTarget) return false;
  cursor_x_ = suggestion_->target_x;
  cursor_y_ = suggestion_->target_y;
  return true;
}

bool ConsoleModel::snap(const std::string& file, bool three_d) {
  if (!scene_ || !world_) return reject("no scene or world state to draw yet");
  const std::string path = file.empty() || file[0] == '/' ? file : options_.snap_dir + "/" + file;
  try {
    sim::World world(scene_);
    world.restore(msg::snapshotOf(*world_, *scene_));
    mj_forward(world.model(), world.data());
    const std::string title = fmt::format("{} state {}", scene_->label(), world_->state_id);
    if (three_d) {
      render3d::View3dOptions opts;
      opts.caption = title;
      render3d::renderScene3d(world, path, opts);  // no GL context: GlUnavailable, an InputError
    } else {
      sim::RenderOptions opts;
      opts.title = title;
      opts.view = sim::RenderView::shelf();
      sim::renderScene(world, path, opts);
    }
  } catch (const InputError& e) {
    return reject(e.what());
  }
  return say("wrote " + path);
}

// ---- commands ----

bool ConsoleModel::onCommand(const std::string& line) {
  const auto w = words(line);
  if (w.empty()) return true;
  const std::string& cmd = w[0];
  auto arity = [&](size_t n, const char* usage) {
    if (w.size() != n + 1) return reject(fmt::format("usage: {}", usage));
    return true;
  };
  if (cmd == "push") {
    if (w.size() != 4 && w.size() != 5) return reject("usage: push OBJ X Y [RADIUS] (metres)");
    const auto x = number(w[2]), y = number(w[3]);
    if (!x) return reject(fmt::format("push: X '{}' is not a number", w[2]));
    if (!y) return reject(fmt::format("push: Y '{}' is not a number", w[3]));
    std::optional<double> radius;
    if (w.size() == 5 && !(radius = number(w[4])))
      return reject(fmt::format("push: RADIUS '{}' is not a number", w[4]));
    return sendPush(w[1], *x, *y, radius);
  }
  if (cmd == "reach") return arity(0, "reach") && sendReach();
  if (cmd == "suggest") return arity(0, "suggest") && showSuggestion();
  if (cmd == "accept") return arity(0, "accept") && acceptSuggestion();
  if (cmd == "cancel") return arity(0, "cancel") && cancel();
  if (cmd == "estop") {
    if (w.size() == 1) return estop(true);
    if (w.size() == 2 && w[1] == "reset") return estop(false);
    return reject("estop: 'estop' engages, 'estop reset' releases");
  }
  if (cmd == "snap") {
    if (w.size() == 3 && w[2] != "top" && w[2] != "3d") return reject(fmt::format("snap: view '{}' is top or 3d", w[2]));
    if (w.size() != 2 && w.size() != 3) return reject("usage: snap FILE.png|FILE.svg [top|3d]");
    return snap(w[1], w.size() == 3 && w[2] == "3d");
  }
  if (cmd == "help") {
    help_ = !help_;
    return say(help_ ? "help: any key closes it" : "");
  }
  if (cmd == "quit" || cmd == "q") {
    quit_ = true;
    return say("quit");
  }
  return reject(fmt::format("unknown command '{}' (help lists them)", cmd));
}

std::vector<std::string> ConsoleModel::helpLines() const {
  return {
      "grtc-console: guide the session (docs/console.md)",
      "",
      "keys:  0-9/Tab select an object   Enter choose it, then Enter send the target",
      "       arrows/hjkl move the cursor 1 cm, Shift+arrows/HJKL 5 cm   Esc abort",
      "       [ ] target disc radius -/+ 1 cm (0.02..0.30 m)",
      "       r reach   s show suggestion   a accept it   e edit it   c cancel   p/P snapshot (top/3D)",
      "       ! E-STOP (halts the robot)   : command line   ? help   q quit   mouse: click",
      "commands:  push OBJ X Y [RADIUS]   reach   suggest   accept   cancel   estop [reset]",
      "           snap FILE.png|FILE.svg [top|3d]   help   quit",
      "map: x (into the shelf) left->right, y up; # walls, digits objects,",
      "     G the goal, @ gripper, = fingers, - arm, + cursor, o target disc,",
      "     S the suggestion's target",
  };
}

}  // namespace grtc::console
