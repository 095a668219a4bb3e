#include "grtc/messaging/session_log.h"

#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "grtc/common/errors.h"
#include "grtc/messaging/channels.h"

namespace grtc::msg {

std::string defaultLogDir() {
  if (const char* dir = std::getenv("GRTC_LOG_DIR"); dir && *dir) return dir;
  if (const char* state = std::getenv("XDG_STATE_HOME"); state && *state) return std::string(state) + "/grtc/sessions";
  const char* home = std::getenv("HOME");
  return std::string(home && *home ? home : ".") + "/.local/state/grtc/sessions";
}

SessionLog::SessionLog(RawBus& bus, const std::string& path, const Clock& clock) : path_(path), clock_(clock) {
  std::error_code ec;
  const auto dir = std::filesystem::path(path).parent_path();
  if (!dir.empty()) std::filesystem::create_directories(dir, ec);
  file_ = std::make_unique<lcm::LogFile>(path, "w");
  if (!file_->good()) throw InputError(fmt::format("session log {}: cannot open for writing", path));
  sub_ = bus.subscribe(channel::kAllRegex, [this](const RawMessage& m) { onRaw(m); });
}

void SessionLog::onRaw(const RawMessage& m) {
  lcm::LogEvent event;
  event.eventnum = events_;
  event.timestamp = m.recv_utime ? m.recv_utime : clock_.wallUtime();
  event.channel = std::string(m.channel);
  event.datalen = static_cast<int32_t>(m.size);
  event.data = const_cast<void*>(m.data);  // LogFile::writeEvent only reads it
  if (file_->writeEvent(&event) == 0) ++events_;
  // A killed process keeps what it logged up to the last message.
  std::fflush(file_->getFilePtr());
}

}  // namespace grtc::msg
