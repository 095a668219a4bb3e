// Actions from the operator console (GRTC_ACTION), for --source console.
// Mixed initiative: each time the session asks, the heuristic's proposal for
// the same state is published on GRTC_SUGGESTION while the operator chooses.
// Actions that arrive while the session plans are kept in order (the operator
// may type ahead); each (sender, action_id) is taken once. The wait ends with
// the session's T_overall, counted from sessionStarted().
//
// Threads: next() on the session's thread; onAction() and wake() from the
// bus thread.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "grtc/common/clock.h"
#include "grtc/messaging/bus.h"
#include "grtc/planner/actions.h"
#include "grtc_msgs/action_t.hpp"

namespace grtc::coordinator {

class ConsoleSource : public planner::ActionSource {
 public:
  /// `seed`: the heuristic's; `overall_time_s`: the session's T_overall;
  /// `target_radius_m`: the session's disc (d / 2), which suggestions carry;
  /// `stop`: the session is being stopped.
  ConsoleSource(msg::Bus& bus, const Clock& clock, std::string session_id, unsigned seed, double overall_time_s,
                double target_radius_m, const std::atomic<bool>& stop, bool verbose = true);

  std::optional<planner::HighLevelAction> next(const sim::World& world,
                                               const std::vector<planner::ActionOutcome>& history) override;
  std::string name() const override { return "console"; }

  /// The session's T_overall runs from `t0`.
  void sessionStarted(Clock::time_point t0);
  /// An action for this session (or for any: empty session_id), with the
  /// operator's target radius.
  void onAction(const grtc_msgs::action_t& m);
  void wake();

 private:
  void suggest(const sim::World& world, const std::vector<planner::ActionOutcome>& history);

  msg::Bus& bus_;
  const Clock& clock_;
  const std::string session_id_;
  const double overall_time_s_;
  const double target_radius_m_;
  const std::atomic<bool>& stop_;
  const bool verbose_;
  std::unique_ptr<planner::ActionSource> heuristic_;
  int64_t suggestions_ = 0;

  std::mutex mutex_;
  std::condition_variable changed_;
  Clock::time_point t0_;
  std::deque<planner::HighLevelAction> actions_;
  std::map<std::string, int64_t> last_action_id_;  ///< by sender
};

}  // namespace grtc::coordinator
