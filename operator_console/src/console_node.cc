#include "grtc/console/console_node.h"

#include <stdexcept>

#include "grtc/messaging/channels.h"
#include "grtc_msgs/estop_t.hpp"
#include "grtc_msgs/plan_cancel_t.hpp"

namespace grtc::console {

namespace ch = msg::channel;

ConsoleNode::ConsoleNode(msg::Bus& bus, ConsoleOptions options)
    : bus_(bus),
      model_(
          [this](const grtc_msgs::action_t& a) {
            grtc_msgs::action_t m = a;
            bus_.publish(ch::kAction, m);
          },
          [this](const std::string& session) {
            grtc_msgs::plan_cancel_t c{};
            c.session_id = session;
            c.request_id = "*";  // the subproblem in progress, whatever its id
            c.reason = "operator";
            bus_.publish(ch::kPlanCancel, c);
          },
          std::move(options), [&clock = bus.clock()] { return secondsOf(clock); }) {
  model_.setEstopSink([this](bool engage) {
    for (int i = 0; i < kEstopCopies; ++i) {
      grtc_msgs::estop_t e{};
      e.command = engage ? grtc_msgs::estop_t::COMMAND_ENGAGE : grtc_msgs::estop_t::COMMAND_RESET;
      e.reason = "operator console";
      bus_.publish(ch::kEstop, e);
    }
  });
  ConsoleModel& m = model_;
  subs_.push_back(bus_.subscribe<grtc_msgs::scene_t>(ch::kScene, [&m](const auto& s) { m.onScene(s); }));
  subs_.push_back(bus_.subscribe<grtc_msgs::world_state_t>(ch::kWorldState, [&m](const auto& s) { m.onWorldState(s); }));
  subs_.push_back(
      bus_.subscribe<grtc_msgs::session_status_t>(ch::kSessionStatus, [&m](const auto& s) { m.onSessionStatus(s); }));
  subs_.push_back(bus_.subscribe<grtc_msgs::action_t>(ch::kSuggestion, [&m](const auto& s) { m.onSuggestion(s); }));
  subs_.push_back(
      bus_.subscribe<grtc_msgs::action_outcome_t>(ch::kActionOutcome, [&m](const auto& s) { m.onActionOutcome(s); }));
  subs_.push_back(
      bus_.subscribe<grtc_msgs::bridge_status_t>(ch::kBridgeStatus, [&m](const auto& s) { m.onBridgeStatus(s); }));
}

void ConsoleNode::pump(int timeout_ms) {
  if (!bus_.handle(timeout_ms)) throw std::runtime_error("the bus failed to receive");
}

}  // namespace grtc::console
