#include "worker_pool.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace grtc::bench {
namespace {

constexpr size_t kOutCap = 1 << 20;   // a record is a few hundred bytes; more is garbage anyway
constexpr size_t kErrTail = 4096;

double secondsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

void closeFd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

}  // namespace

bool FinishedWorker::exitedCleanly() const {
  return !killed_at_deadline && WIFEXITED(wait_status) && WEXITSTATUS(wait_status) == 0;
}

std::string FinishedWorker::statusText() const {
  if (killed_at_deadline) return fmt::format("killed after {:.0f} s (past its deadline)", wall_s);
  if (WIFEXITED(wait_status)) return fmt::format("exit {}", WEXITSTATUS(wait_status));
  if (WIFSIGNALED(wait_status))
    return fmt::format("killed by signal {} ({})", WTERMSIG(wait_status), strsignal(WTERMSIG(wait_status)));
  return fmt::format("wait status {}", wait_status);
}

WorkerPool::~WorkerPool() {
  for (Child& c : children_) {
    ::kill(c.pid, SIGKILL);
    ::waitpid(c.pid, nullptr, 0);
    closeFd(c.out_fd);
    closeFd(c.err_fd);
  }
}

void WorkerPool::start(size_t id, const std::vector<std::string>& argv, double deadline_s) {
  // Everything the child needs is prepared before fork(): between fork and
  // exec only async-signal-safe calls are allowed.
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const std::string exec_failed = fmt::format("cannot execute {}: ", argv.at(0));
  const pid_t parent = ::getpid();

  int out[2], err[2];
  if (::pipe2(out, O_CLOEXEC) != 0) throw std::runtime_error(fmt::format("pipe: {}", std::strerror(errno)));
  if (::pipe2(err, O_CLOEXEC) != 0) {
    ::close(out[0]), ::close(out[1]);
    throw std::runtime_error(fmt::format("pipe: {}", std::strerror(errno)));
  }
  const pid_t pid = ::fork();
  if (pid < 0) {
    for (int fd : {out[0], out[1], err[0], err[1]}) ::close(fd);
    throw std::runtime_error(fmt::format("fork: {}", std::strerror(errno)));
  }
  if (pid == 0) {
    // A run outlives no harness: if the parent dies (killed, Ctrl-C), so does the child.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);
    const int null_in = ::open("/dev/null", O_RDONLY);
    if (null_in >= 0) ::dup2(null_in, 0);
    ::dup2(out[1], 1);
    ::dup2(err[1], 2);
    ::execv(args[0], args.data());
    const char* why = std::strerror(errno);
    [[maybe_unused]] ssize_t w = ::write(2, exec_failed.data(), exec_failed.size());
    w = ::write(2, why, std::strlen(why));
    ::_exit(127);
  }
  ::close(out[1]);
  ::close(err[1]);
  for (int fd : {out[0], err[0]}) ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
  Child c;
  c.id = id;
  c.pid = pid;
  c.out_fd = out[0];
  c.err_fd = err[0];
  c.started = std::chrono::steady_clock::now();
  c.deadline = c.started + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                               std::chrono::duration<double>(deadline_s));
  children_.push_back(std::move(c));
}

void WorkerPool::drain(int& fd, std::string& buffer, size_t cap, bool keep_tail) {
  char chunk[65536];
  while (fd >= 0) {
    const ssize_t n = ::read(fd, chunk, sizeof chunk);
    if (n > 0) {
      if (keep_tail) {
        buffer.append(chunk, static_cast<size_t>(n));
        if (buffer.size() > cap) buffer.erase(0, buffer.size() - cap);
      } else if (buffer.size() < cap) {
        buffer.append(chunk, std::min(static_cast<size_t>(n), cap - buffer.size()));
      }
    } else if (n == 0) {
      closeFd(fd);  // EOF
    } else if (errno == EINTR) {
      continue;
    } else {
      if (errno != EAGAIN && errno != EWOULDBLOCK) closeFd(fd);
      return;
    }
  }
}

std::vector<FinishedWorker> WorkerPool::poll(int timeout_ms) {
  std::vector<pollfd> fds;
  for (const Child& c : children_)
    for (int fd : {c.out_fd, c.err_fd})
      if (fd >= 0) fds.push_back({fd, POLLIN, 0});
  // Wake up for the nearest deadline too.
  const auto now = std::chrono::steady_clock::now();
  for (const Child& c : children_) {
    if (c.killed) continue;
    const auto left_ms = std::chrono::duration_cast<std::chrono::milliseconds>(c.deadline - now).count();
    timeout_ms = static_cast<int>(std::clamp<long long>(left_ms + 1, 0, timeout_ms));
  }
  if (!fds.empty() && ::poll(fds.data(), fds.size(), timeout_ms) < 0 && errno != EINTR)
    throw std::runtime_error(fmt::format("poll: {}", std::strerror(errno)));

  std::vector<FinishedWorker> finished;
  for (auto it = children_.begin(); it != children_.end();) {
    Child& c = *it;
    drain(c.out_fd, c.out, kOutCap, /*keep_tail=*/false);
    drain(c.err_fd, c.err, kErrTail, /*keep_tail=*/true);
    if (!c.killed && std::chrono::steady_clock::now() >= c.deadline) {
      ::kill(c.pid, SIGKILL);
      c.killed = true;
    }
    if (c.out_fd >= 0 || c.err_fd >= 0) {
      ++it;
      continue;
    }
    // Both pipes at EOF: the child has exited or is about to.
    FinishedWorker f;
    f.id = c.id;
    while (::waitpid(c.pid, &f.wait_status, 0) < 0 && errno == EINTR) {
    }
    f.killed_at_deadline = c.killed;
    f.out = std::move(c.out);
    f.err_tail = std::move(c.err);
    f.wall_s = secondsSince(c.started);
    finished.push_back(std::move(f));
    it = children_.erase(it);
  }
  return finished;
}

}  // namespace grtc::bench
