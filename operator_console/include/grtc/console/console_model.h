// The operator console's state and input handling, without a terminal or LCM.
//
// The model holds what the bus last said (scene, world state, session status,
// the coordinator's suggestion, the robot bridge's status) and turns the
// operator's keys and typed commands into actions. Every action leaves
// through the ActionSink, after validation against the scene (unknown object,
// the goal as a push object, a target outside the shelf interior, a value that
// is not a number: a message in the status line and nothing sent). The TUI
// (tui.h) and the scripted mode (script_runner.h) are thin drivers around it;
// tests drive it directly.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "grtc/common/clock.h"
#include "grtc/common/problem_limits.h"
#include "grtc/console/change_report.h"
#include "grtc/sim/scene.h"
#include "grtc_msgs/action_outcome_t.hpp"
#include "grtc_msgs/action_t.hpp"
#include "grtc_msgs/bridge_status_t.hpp"
#include "grtc_msgs/scene_t.hpp"
#include "grtc_msgs/session_status_t.hpp"
#include "grtc_msgs/world_state_t.hpp"

namespace grtc::console {

/// Keys the model understands besides printable characters; the TUI maps
/// its terminal's codes onto these.
namespace key {
inline constexpr int kEnter = '\n';
inline constexpr int kTab = '\t';
inline constexpr int kEsc = 27;
inline constexpr int kBackspace = 127;
inline constexpr int kUp = 0x10000, kDown = 0x10001, kLeft = 0x10002, kRight = 0x10003;
inline constexpr int kShiftUp = 0x10010, kShiftDown = 0x10011, kShiftLeft = 0x10012, kShiftRight = 0x10013;
}  // namespace key

using ActionSink = std::function<void(const grtc_msgs::action_t&)>;
/// Called with the session id when the operator cancels (the app publishes
/// plan_cancel_t on GRTC_PLAN_CANCEL).
using CancelSink = std::function<void(const std::string& session_id)>;
/// Called when the operator engages (true) or resets (false) the robot's
/// e-stop (the app publishes estop_t on GRTC_ESTOP).
using EstopSink = std::function<void(bool engage)>;
/// Monotonic seconds (injectable for tests; default: the system clock).
using NowFn = std::function<double()>;
/// A clock's monotonic time in seconds (a NowFn over a Clock).
inline double secondsOf(const Clock& clock) {
  return std::chrono::duration<double>(clock.now().time_since_epoch()).count();
}

/// A bridge status older than this means the bridge is gone: 6 missed 4 Hz
/// heartbeats, the same period after which the bridge's own watchdog stops
/// the robot when the coordinator falls silent.
inline constexpr double kBridgeSilentS = 1.5;

struct ConsoleOptions {
  std::string session_id;  ///< follow only this session ("" = the latest one)
  std::string snap_dir = ".";
  double cursor_step_m = 0.01;
  double cursor_big_step_m = 0.05;
  /// The target disc's radius at start (the paper's d = 0.2 m); '[' and ']'
  /// change it by kRadiusStepM within kMinTargetRadiusM..kMaxTargetRadiusM.
  double target_radius_m = kDefaultTargetRadiusM;
};

/// What one '[' or ']' changes the target radius by, m.
inline constexpr double kRadiusStepM = 0.01;

class ConsoleModel {
 public:
  enum class Mode {
    kBrowse,   ///< choosing an object (digits, Tab, Enter, click)
    kTarget,   ///< an object chosen: the cursor places its target (arrows, Enter, click)
    kCommand,  ///< typing a ':' command line
  };

  ConsoleModel(ActionSink on_action, CancelSink on_cancel, ConsoleOptions options = {}, NowFn now = {});

  // ---- from the bus ----
  /// Loads the MJCF (Scene::loadString); a scene that does not load is a status message.
  void onScene(const grtc_msgs::scene_t& m);
  /// Same with a scene already loaded (tests, or a file).
  void setScene(std::shared_ptr<const sim::Scene> scene, const std::string& scene_id);
  void onWorldState(const grtc_msgs::world_state_t& m);
  void onSessionStatus(const grtc_msgs::session_status_t& m);
  void onSuggestion(const grtc_msgs::action_t& m);
  /// The result of an action of the followed session: shown in the status line.
  void onActionOutcome(const grtc_msgs::action_outcome_t& m);
  /// The last outcome shown ("" before any).
  const std::string& lastOutcome() const { return last_outcome_; }
  /// What the last action sent from here changed (change_report.h), once its
  /// outcome and a later world state arrived; empty from the next action on.
  std::optional<ChangeReport> lastChange() const;
  /// The robot bridge's heartbeat: kept whatever its session (it is the robot).
  void onBridgeStatus(const grtc_msgs::bridge_status_t& m);

  // ---- from the operator ----
  /// '!' or `estop`: halt the robot (latched in the bridge); `estop reset` releases it.
  bool estop(bool engage);
  /// Without one, '!' says there is no e-stop here and sends nothing.
  void setEstopSink(EstopSink sink) { on_estop_ = std::move(sink); }
  /// One key press (printable characters, or key::*). True when the screen changed.
  bool onKey(int key);
  /// One command line ("push obj_2 1.48 -0.15", "reach", ...), without the ':'.
  /// False when it was rejected (the reason is the status message).
  bool onCommand(const std::string& line);
  /// A click at a world point: selects the object there (browse) or places the
  /// target (target mode). `tolerance_m`: how far from an object still hits it.
  void onClick(double x, double y, double tolerance_m);

  // ---- what the views show ----
  const sim::Scene* scene() const { return scene_.get(); }
  const std::optional<grtc_msgs::world_state_t>& world() const { return world_; }
  const std::optional<grtc_msgs::session_status_t>& status() const { return status_; }
  const std::optional<grtc_msgs::action_t>& suggestion() const { return suggestion_; }
  const std::optional<grtc_msgs::bridge_status_t>& bridgeStatus() const { return bridge_; }
  /// The status area's robot line at `now_s` (this model's clock), at most
  /// `max_cols` characters: the least important fields go first, then the end
  /// is cut ("..."). "robot: no bridge" before any status, "robot: bridge
  /// silent N s" when the last one is older than kBridgeSilentS.
  std::string robotLine(double now_s, size_t max_cols) const;
  /// The robot needs the operator's eyes: e-stop latched, or the bridge silent.
  bool robotAlert(double now_s) const;
  /// The model's clock (receive times and the guidance clock use it).
  double now() const { return now_(); }
  bool suggestionShown() const { return suggestion_shown_ && suggestion_.has_value(); }
  Mode mode() const { return mode_; }
  const std::string& selected() const { return selected_; }  ///< "" when none
  double cursorX() const { return cursor_x_; }
  double cursorY() const { return cursor_y_; }
  /// The radius pushes are sent with and the map's disc is drawn with, m.
  double targetRadius() const { return target_radius_m_; }
  const std::string& commandLine() const { return command_; }
  const std::string& message() const { return message_; }
  bool helpShown() const { return help_; }
  bool quitRequested() const { return quit_; }
  /// The session followed: --session-id, else the latest status's.
  std::string sessionId() const;
  /// The status's state, "" before any status.
  std::string sessionState() const { return status_ ? status_->state : std::string(); }
  /// True while the session waits for guidance and no action was sent for
  /// the current action index (what `wait guidance` waits for).
  bool awaitingGuidance() const;
  int64_t lastActionId() const { return action_id_; }
  std::vector<std::string> helpLines() const;

  /// The number in an object's name ("obj_7" -> 7), -1 if none.
  static int objectNumber(const std::string& name);

 private:
  /// `radius_m`: the disc's (unset: the console's current one).
  bool sendPush(const std::string& object, double x, double y, std::optional<double> radius_m = std::nullopt);
  /// '[' / ']': the target radius by `delta_m`, kept within the wire's bounds.
  bool resizeTarget(double delta_m);
  std::string last_outcome_;
  bool sendReach();
  bool send(grtc_msgs::action_t a);
  bool cancel();
  /// `three_d`: MuJoCo's perspective view (render3d), else the top-down shelf view.
  bool snap(const std::string& file, bool three_d = false);
  bool showSuggestion();
  bool acceptSuggestion();
  bool editSuggestion();
  bool reject(const std::string& why);
  bool say(const std::string& what);
  bool keyBrowseOrTarget(int key);
  void selectByDigit(int digit);
  void cycleSelection();
  void enterTarget(const std::string& object);
  int worldIndex(const std::string& name) const;
  std::string objectAtCursor(double x, double y, double tolerance_m) const;

  ActionSink on_action_;
  CancelSink on_cancel_;
  EstopSink on_estop_;
  ConsoleOptions options_;
  NowFn now_;

  std::shared_ptr<const sim::Scene> scene_;
  std::string scene_id_;
  std::optional<grtc_msgs::world_state_t> world_;
  std::optional<grtc_msgs::session_status_t> status_;
  std::optional<grtc_msgs::action_t> suggestion_;
  std::optional<grtc_msgs::bridge_status_t> bridge_;
  double bridge_received_s_ = 0;  ///< now() when bridge_ arrived
  bool suggestion_shown_ = false;

  Mode mode_ = Mode::kBrowse;
  std::string selected_;
  int digit_buffer_ = -1;
  double cursor_x_ = 0, cursor_y_ = 0;
  double target_radius_m_ = kDefaultTargetRadiusM;
  std::string command_;
  std::string message_;
  bool help_ = false;
  bool quit_ = false;
  int snap_count_ = 0;

  int64_t action_id_ = 0;
  std::optional<grtc_msgs::world_state_t> sent_world_;  ///< the world when the last action was sent
  grtc_msgs::action_t sent_action_{};
  bool sent_outcome_ = false;  ///< its outcome arrived
  /// Guidance clock: started when (session, action_index) first shows "guidance".
  std::string guidance_key_;
  double guidance_t0_ = -1;
  std::string sent_key_;  ///< (session, action_index) of the last action sent
};

}  // namespace grtc::console
