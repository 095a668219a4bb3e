// The ffmpeg command as a child process reading raw RGB frames on its
// standard input (video.cc). Internal to grtc_sim.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <string>
#include <vector>

#include "grtc/sim/video.h"

namespace grtc::sim::detail {

/// The path of the executable `name` found on PATH, or "" when there is none.
std::string findOnPath(const std::string& name);

class FfmpegPipe {
 public:
  /// Starts ffmpeg writing `format` to `part_path`; `palette_png` (GIF only)
  /// is the picture the palette is made from. Throws InputError when ffmpeg
  /// cannot be started.
  FfmpegPipe(VideoFormat format, const std::string& part_path, int width, int height, double fps,
             const std::string& palette_png);
  /// Unfinished: stops ffmpeg (its partial output is the caller's to remove).
  ~FfmpegPipe();
  FfmpegPipe(const FfmpegPipe&) = delete;
  FfmpegPipe& operator=(const FfmpegPipe&) = delete;

  /// One frame, width * height * 3 bytes. Throws InputError when ffmpeg has
  /// stopped (with its last message).
  void write(const std::vector<uint8_t>& rgb);
  /// Closes the pipe and waits; throws InputError unless ffmpeg exits 0.
  void finish();

 private:
  [[noreturn]] void fail(const std::string& what);
  std::string lastMessage() const;

  pid_t pid_ = -1;
  int fd_ = -1;
  std::string log_path_;  ///< ffmpeg's stderr
};

}  // namespace grtc::sim::detail
