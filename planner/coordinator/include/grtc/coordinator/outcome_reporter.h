// Publishes the outcome of each action (GRTC_ACTION_OUTCOME) as the session
// asks its source for the next one (the history then holds it), whatever
// the source; flush() at the session's end reports the rest.
//
// Threads: the session's.
#pragma once

#include <cstddef>
#include <string>

#include "grtc/messaging/bus.h"
#include "grtc/planner/actions.h"
#include "grtc/planner/guided_session.h"

namespace grtc::coordinator {

class OutcomeReporter : public planner::ActionSource {
 public:
  /// Wraps `inner` (which must outlive it).
  OutcomeReporter(msg::Bus& bus, std::string session_id, planner::ActionSource& inner);

  std::optional<planner::HighLevelAction> next(const sim::World& world,
                                               const std::vector<planner::ActionOutcome>& history) override;
  /// At the session's end: the actions it did not ask past (the last push
  /// before running out of time, say) get their outcome too.
  void flush(const planner::SessionResult& r);
  std::string name() const override { return inner_.name(); }
  long long filteredProposals() const override { return inner_.filteredProposals(); }

 private:
  void publish(const planner::ActionOutcome& o, int index);

  msg::Bus& bus_;
  const std::string session_id_;
  planner::ActionSource& inner_;
  size_t reported_ = 0;
};

}  // namespace grtc::coordinator
