// Reaches planned beside the session (issue 12 §3): while an action is being
// planned or executed, capacity of its own (a spare worker, a spare core)
// keeps planning the reach from the latest verified state; a plan it finds
// ends the session at once, executed as any plan is.
//
// The session drives it: start() on every new state, ready()/take() between
// and during its own subproblems (ready() also cancels the action being
// planned). A result is for the state it was started from; the session drops
// it when the world has moved on.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "grtc/planner/subproblem.h"

namespace grtc::planner {

/// A reach plan found in the background, with the state it starts from.
struct BackgroundPlan {
  sim::Snapshot start;
  PlanResult result;  ///< success, verified (re-simulated) like any solver's
};

class BackgroundReach {
 public:
  virtual ~BackgroundReach() = default;
  /// Whether there is capacity for it now; without, the session interleaves
  /// its reach probes with the actions instead.
  virtual bool available() const = 0;
  /// Plans `sub` (a reach) until a plan is found, its time limit ends or the
  /// next start()/stop(); replaces whatever was being planned and drops a
  /// plan not yet taken.
  virtual void start(const Subproblem& sub) = 0;
  /// A plan was found for the last start() and not yet taken. Thread-safe:
  /// the session's subproblems poll it to stop early.
  virtual bool ready() const = 0;
  /// The plan found, once.
  virtual std::optional<BackgroundPlan> take() = 0;
  /// Stops planning; returns when nothing of it runs any more.
  virtual void stop() = 0;
  /// Planning time spent by finished or stopped background reaches.
  virtual double planningTime() const = 0;
};

/// The background reach on a thread of this process, with any solver (in
/// process: a LocalSolver). Use it where a core is spare: with --jobs equal
/// to the cores, two threads share one core and gain nothing.
class ThreadedBackgroundReach : public BackgroundReach {
 public:
  /// `available`: whether the solver has capacity now (default: always).
  explicit ThreadedBackgroundReach(SubproblemSolver& solver, std::function<bool()> available = {})
      : solver_(solver), available_(std::move(available)) {}
  ~ThreadedBackgroundReach() override { stop(); }
  ThreadedBackgroundReach(const ThreadedBackgroundReach&) = delete;
  ThreadedBackgroundReach& operator=(const ThreadedBackgroundReach&) = delete;

  bool available() const override { return !available_ || available_(); }
  void start(const Subproblem& sub) override;
  bool ready() const override { return ready_; }
  std::optional<BackgroundPlan> take() override;
  void stop() override;
  double planningTime() const override;

 private:
  SubproblemSolver& solver_;
  std::function<bool()> available_;
  std::thread thread_;
  std::shared_ptr<std::atomic<bool>> cancel_;  ///< the running reach's own flag
  mutable std::mutex mutex_;
  std::optional<BackgroundPlan> found_;
  std::atomic<bool> ready_{false};
  double planning_time_s_ = 0.0;
};

}  // namespace grtc::planner
