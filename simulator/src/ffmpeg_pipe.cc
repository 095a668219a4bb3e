#include "ffmpeg_pipe.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "grtc/common/errors.h"

extern char** environ;

namespace grtc::sim::detail {

std::string findOnPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    // (a path, not string +: GCC 12 warns falsely on "dir + '/' + name")
    const std::string candidate = (std::filesystem::path(dir.empty() ? "." : dir) / name).string();
    if (access(candidate.c_str(), X_OK) == 0 && !std::filesystem::is_directory(candidate)) return candidate;
  }
  return "";
}

FfmpegPipe::FfmpegPipe(VideoFormat format, const std::string& part_path, int width, int height, double fps,
                       const std::string& palette_png) {
  std::vector<std::string> args = {"ffmpeg", "-hide_banner", "-loglevel", "error", "-y",
                                   "-f", "rawvideo", "-pixel_format", "rgb24",
                                   "-video_size", fmt::format("{}x{}", width, height),
                                   "-framerate", fmt::format("{:g}", fps), "-i", "pipe:0"};
  if (format == VideoFormat::kMp4) {
    // yuv420p: what every player decodes; +faststart: playable while loading.
    for (const char* a : {"-c:v", "libx264", "-preset", "veryfast", "-crf", "23", "-pix_fmt", "yuv420p",
                          "-movflags", "+faststart", "-f", "mp4"})
      args.emplace_back(a);
  } else {
    // One palette for the whole video, from a picture holding every colour
    // drawn: one pass, and memory does not grow with the video's length.
    // No dithering: flat drawings compress far better undithered.
    args.insert(args.end(), {"-i", palette_png, "-filter_complex",
                             "[1:v]palettegen=max_colors=64:reserve_transparent=1[p];"
                             "[0:v][p]paletteuse=dither=none:diff_mode=rectangle",
                             "-f", "gif"});
  }
  args.push_back(part_path);

  log_path_ = (std::filesystem::temp_directory_path() / fmt::format("grtc-ffmpeg-{}-XXXXXX", getpid())).string();
  const int log_fd = mkstemp(log_path_.data());
  if (log_fd < 0) throw InputError(fmt::format("video: cannot create a temporary file ({})", std::strerror(errno)));
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) {
    close(log_fd);
    throw InputError(fmt::format("video: cannot make a pipe ({})", std::strerror(errno)));
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[0], 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, log_fd, 2);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int rc = posix_spawnp(&pid_, "ffmpeg", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(fds[0]);
  close(log_fd);
  if (rc != 0) {
    close(fds[1]);
    pid_ = -1;
    std::filesystem::remove(log_path_);
    throw InputError(fmt::format("video: cannot start ffmpeg ({})", std::strerror(rc)));
  }
  fd_ = fds[1];
}

FfmpegPipe::~FfmpegPipe() {
  if (fd_ >= 0) close(fd_);
  if (pid_ > 0) {
    kill(pid_, SIGTERM);
    int status = 0;
    while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
  }
  std::error_code ec;
  if (!log_path_.empty()) std::filesystem::remove(log_path_, ec);
}

std::string FfmpegPipe::lastMessage() const {
  std::ifstream in(log_path_);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last.empty() ? "no message" : last;
}

void FfmpegPipe::fail(const std::string& what) {
  if (fd_ >= 0) close(fd_);
  fd_ = -1;
  int status = 0;
  while (pid_ > 0 && waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
  const std::string code = WIFEXITED(status) ? fmt::format("exit {}", WEXITSTATUS(status))
                                             : fmt::format("signal {}", WTERMSIG(status));
  throw InputError(fmt::format("{}: ffmpeg failed ({}): {}", what, code, lastMessage()));
}

void FfmpegPipe::write(const std::vector<uint8_t>& rgb) {
  size_t done = 0;
  while (done < rgb.size()) {
    const ssize_t n = ::write(fd_, rgb.data() + done, rgb.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("video");  // EPIPE: ffmpeg is gone (SIGPIPE is ignored meanwhile: video.cc)
    done += static_cast<size_t>(n);
  }
}

void FfmpegPipe::finish() {
  close(fd_);
  fd_ = -1;
  int status = 0;
  while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string code = WIFEXITED(status) ? fmt::format("exit {}", WEXITSTATUS(status))
                                               : fmt::format("signal {}", WTERMSIG(status));
    throw InputError(fmt::format("video: ffmpeg failed ({}): {}", code, lastMessage()));
  }
}

}  // namespace grtc::sim::detail
