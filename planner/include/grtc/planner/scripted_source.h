// Actions read from a file: for tests, for replaying a recorded operator, and
// for benchmarking recorded guidance.
//
// Format (JSON lines; blank lines and lines starting with '#' are skipped):
//   {"action": "push", "object": "obj_3", "x": 1.50, "y": 0.12}
//   {"action": "push", "object": "obj_4", "x": 1.40, "y": -0.1, "radius": 0.15}
//   {"action": "reach"}
// "radius" (m, optional): the target disc's, else the session's d / 2.
// Actions are proposed in file order whatever became of the previous ones;
// after the last line the source is exhausted. Whether an object exists or a
// target is inside the shelf is checked by the session (a rejected action),
// not here; a line that is not such an object is an InputError naming the
// file and line.
#pragma once

#include <string>
#include <vector>

#include "grtc/planner/actions.h"

namespace grtc::planner {

class ScriptedSource : public ActionSource {
 public:
  explicit ScriptedSource(std::vector<HighLevelAction> actions, std::string label = "script");
  /// Reads an action file; throws InputError if unreadable or malformed.
  static ScriptedSource fromFile(const std::string& path);
  /// Parses the text of an action file; `label` names it in messages.
  static std::vector<HighLevelAction> parse(const std::string& text, const std::string& label);

  std::optional<HighLevelAction> next(const sim::World& current,
                                      const std::vector<ActionOutcome>& history) override;
  std::string name() const override { return "scripted:" + label_; }
  size_t size() const { return actions_.size(); }

 private:
  std::vector<HighLevelAction> actions_;
  std::string label_;
  size_t next_ = 0;
};

/// Writes actions in the same format (for recording a session).
std::string formatActions(const std::vector<HighLevelAction>& actions);

}  // namespace grtc::planner
