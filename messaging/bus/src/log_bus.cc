#include "grtc/messaging/log_bus.h"

#include <fmt/format.h>

#include <vector>

#include "grtc/common/errors.h"

namespace grtc::msg {

LogBus::LogBus(const std::string& path) : path_(path), file_(path, "r") {
  if (!file_.good()) throw InputError(fmt::format("log {}: cannot open for reading", path));
}

bool LogBus::publish(const std::string&, const void*, size_t) { return false; }

Subscription LogBus::subscribe(const std::string& channel_regex, RawHandler handler) {
  const int id = next_id_++;
  subs_[id] = std::make_shared<Entry>(Entry{std::regex(channel_regex), std::move(handler)});
  return Subscription(alive_, [this, id] { subs_.erase(id); });
}

int LogBus::handle(int) {
  if (at_end_) return 0;
  const lcm::LogEvent* e = file_.readNextEvent();
  if (!e) {
    at_end_ = true;
    return 0;
  }
  ++events_;
  std::vector<std::shared_ptr<Entry>> targets;
  for (const auto& [id, entry] : subs_)
    if (std::regex_match(e->channel, entry->pattern)) targets.push_back(entry);
  const RawMessage m{e->channel, e->data, static_cast<size_t>(e->datalen), e->timestamp};
  for (const auto& entry : targets) entry->handler(m);
  return 1;
}

}  // namespace grtc::msg
