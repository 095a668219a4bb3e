#include "grtc/coordinator/outcome_reporter.h"

#include "grtc/messaging/channels.h"
#include "grtc_msgs/action_outcome_t.hpp"

namespace grtc::coordinator {

OutcomeReporter::OutcomeReporter(msg::Bus& bus, std::string session_id, planner::ActionSource& inner)
    : bus_(bus), session_id_(std::move(session_id)), inner_(inner) {}

std::optional<planner::HighLevelAction> OutcomeReporter::next(const sim::World& world,
                                                              const std::vector<planner::ActionOutcome>& history) {
  for (; reported_ < history.size(); ++reported_) publish(history[reported_], static_cast<int>(reported_));
  return inner_.next(world, history);
}

void OutcomeReporter::flush(const planner::SessionResult& r) {
  for (; reported_ < r.actions.size(); ++reported_) publish(r.actions[reported_].outcome, static_cast<int>(reported_));
}

void OutcomeReporter::publish(const planner::ActionOutcome& o, int index) {
  grtc_msgs::action_outcome_t m{};
  m.session_id = session_id_;
  m.action_index = index;
  m.action = planner::describe(o.action);
  m.object = o.action.object;
  m.target_x = o.action.x;
  m.target_y = o.action.y;
  m.success = o.success;
  m.failed_phase = o.failed_phase;
  m.reason = o.reason.substr(0, 1000);
  bus_.publish(msg::channel::kActionOutcome, m);
}

}  // namespace grtc::coordinator
