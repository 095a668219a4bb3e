#include "grtc/coordinator/console_source.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>

#include "grtc/messaging/channels.h"
#include "grtc/messaging/convert.h"
#include "grtc/planner/action_source_factory.h"

namespace grtc::coordinator {

namespace {
constexpr auto kPoll = std::chrono::milliseconds(100);
}  // namespace

ConsoleSource::ConsoleSource(msg::Bus& bus, const Clock& clock, std::string session_id, unsigned seed,
                             double overall_time_s, double target_radius_m, const std::atomic<bool>& stop,
                             bool verbose)
    : bus_(bus),
      clock_(clock),
      session_id_(std::move(session_id)),
      overall_time_s_(overall_time_s),
      target_radius_m_(target_radius_m),
      stop_(stop),
      verbose_(verbose),
      heuristic_(planner::makeActionSource("heuristic", seed)),
      t0_(clock.now()) {}

void ConsoleSource::sessionStarted(Clock::time_point t0) {
  std::lock_guard<std::mutex> lock(mutex_);
  t0_ = t0;
}

std::optional<planner::HighLevelAction> ConsoleSource::next(const sim::World& world,
                                                            const std::vector<planner::ActionOutcome>& history) {
  suggest(world, history);
  std::unique_lock<std::mutex> lock(mutex_);
  while (actions_.empty()) {
    // T_overall includes the operator's time: waiting ends with it.
    if (stop_ || secondsSince(clock_, t0_) >= overall_time_s_) return std::nullopt;
    changed_.wait_for(lock, kPoll);
  }
  planner::HighLevelAction a = actions_.front();
  actions_.pop_front();
  return a;
}

void ConsoleSource::onAction(const grtc_msgs::action_t& m) {
  if (!m.session_id.empty() && m.session_id != session_id_) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    int64_t& last = last_action_id_[m.header.sender_id];
    if (m.action_id <= last) return;  // a re-send of an action already taken
    last = m.action_id;
    actions_.push_back(msg::actionOf(m));
  }
  changed_.notify_all();
}

void ConsoleSource::wake() {
  { std::lock_guard<std::mutex> lock(mutex_); }
  changed_.notify_all();
}

void ConsoleSource::suggest(const sim::World& world, const std::vector<planner::ActionOutcome>& history) {
  const std::optional<planner::HighLevelAction> a = heuristic_->next(world, history);
  if (!a) return;
  grtc_msgs::action_t m = msg::actionMessageOf(*a, target_radius_m_);
  m.session_id = session_id_;
  m.action_id = ++suggestions_;
  m.guidance_s = 0;
  m.reason = msg::sanitizedText(heuristic_->lastReason());
  bus_.publish(msg::channel::kSuggestion, m);
  if (verbose_) spdlog::info("suggestion {}: {}", m.action_id, planner::describe(*a));
}

}  // namespace grtc::coordinator
