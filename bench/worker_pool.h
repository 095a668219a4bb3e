// Child processes for the experiment harness: fork + exec, their stdout and
// stderr collected through pipes, a deadline per child.
//
// Runs live in separate processes because OMPL's random seed is
// process-global (planner::seedOmpl) and a crash in one run must not take
// the experiment down with it. The pool only moves bytes; deciding whether
// a child's output is a record is the caller's business.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstddef>
#include <string>
#include <vector>

namespace grtc::bench {

struct FinishedWorker {
  size_t id = 0;            ///< the caller's id given to start()
  int wait_status = 0;      ///< as from waitpid()
  bool killed_at_deadline = false;
  std::string out;          ///< all of stdout (capped at 1 MiB)
  std::string err_tail;     ///< the last 4 KiB of stderr
  double wall_s = 0.0;
  bool exitedCleanly() const;  ///< exited with status 0, not killed
  std::string statusText() const;  ///< "exit 3", "killed by signal 11", ...
};

class WorkerPool {
 public:
  WorkerPool() = default;
  /// Kills (SIGKILL) and reaps the children still running.
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  /// Starts `argv[0]` with `argv`; killed if still running after `deadline_s`.
  /// Throws std::runtime_error if no process can be created (exec failures
  /// show up as exit 127 with the reason on stderr).
  void start(size_t id, const std::vector<std::string>& argv, double deadline_s);

  size_t running() const { return children_.size(); }

  /// Collects output for up to `timeout_ms` and returns the children that
  /// finished meanwhile (possibly none).
  std::vector<FinishedWorker> poll(int timeout_ms);

 private:
  struct Child {
    size_t id = 0;
    pid_t pid = -1;
    int out_fd = -1, err_fd = -1;  ///< -1 once at EOF
    std::string out, err;
    std::chrono::steady_clock::time_point started, deadline;
    bool killed = false;
  };
  static void drain(int& fd, std::string& buffer, size_t cap, bool keep_tail);
  std::vector<Child> children_;
};

}  // namespace grtc::bench
