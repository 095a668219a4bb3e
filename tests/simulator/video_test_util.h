// Reading videos back for tests: ffprobe for the frame count and duration,
// ffmpeg for the frames as raw RGB (both from Debian's ffmpeg package).
#pragma once

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>
#include <array>

namespace grtc::test {

struct Probe {
  long long frames = -1;
  double duration_s = -1;
  int width = 0, height = 0;
};

inline std::string run(const std::string& command) {
  std::string out;
  FILE* p = popen(command.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  size_t n = 0;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  pclose(p);
  return out;
}

/// Frames counted by decoding (not the container's claim), the container's duration.
inline Probe probe(const std::string& path) {
  const std::string out = run("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                              "stream=nb_read_frames,width,height:format=duration -of default=noprint_wrappers=1 '" +
                              path + "'");
  Probe p;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    const auto eq = line.find('=');
    if (eq == std::string::npos) continue;
    const std::string key = line.substr(0, eq), value = line.substr(eq + 1);
    if (key == "nb_read_frames") p.frames = std::atoll(value.c_str());
    if (key == "duration") p.duration_s = std::atof(value.c_str());
    if (key == "width") p.width = std::atoi(value.c_str());
    if (key == "height") p.height = std::atoi(value.c_str());
  }
  return p;
}

using Frame = std::vector<unsigned char>;

/// Every frame, decoded to width * height * 3 bytes of RGB.
inline std::vector<Frame> decode(const std::string& path, int width, int height) {
  const std::string raw = run("ffmpeg -v error -i '" + path + "' -f rawvideo -pix_fmt rgb24 -");
  const size_t size = static_cast<size_t>(width) * static_cast<size_t>(height) * 3;
  std::vector<Frame> frames;
  for (size_t at = 0; at + size <= raw.size(); at += size) frames.emplace_back(raw.begin() + at, raw.begin() + at + size);
  return frames;
}

/// Pixels inside box {x0, y0, x1, y1} where some channel differs by more
/// than `tolerance` (lossy H.264 moves flat colours by a few levels).
inline long long changedPixels(const Frame& a, const Frame& b, int width, const std::array<int, 4>& box,
                               int tolerance = 24) {
  long long n = 0;
  for (int y = box[1]; y < box[3]; ++y)
    for (int x = box[0]; x < box[2]; ++x) {
      const size_t i = (static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)) * 3;
      for (int c = 0; c < 3; ++c)
        if (std::abs(int(a[i + c]) - int(b[i + c])) > tolerance) {
          ++n;
          break;
        }
    }
  return n;
}

}  // namespace grtc::test
