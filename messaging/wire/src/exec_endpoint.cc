#include "grtc/messaging/exec_endpoint.h"

#include <fmt/format.h>

#include "grtc/messaging/channels.h"
#include "grtc/messaging/convert.h"

namespace grtc::msg {

using grtc_msgs::exec_request_t;
using grtc_msgs::exec_status_t;

std::string execName(const std::string& session_id, const std::string& exec_id) {
  return exec_id.rfind(session_id, 0) == 0 ? exec_id : session_id + "/" + exec_id;
}

std::string execStateName(int8_t s) {
  switch (s) {
    case exec_status_t::STATE_RUNNING: return "running";
    case exec_status_t::STATE_DONE: return "done";
    case exec_status_t::STATE_REFUSED: return "refused";
    case exec_status_t::STATE_FAILED: return "failed";
  }
  return "state " + std::to_string(s);
}

ExecEndpoint::ExecEndpoint(Bus& bus, Runner& runner, Config config, const Clock& clock)
    : bus_(bus), runner_(runner), config_(config), clock_(clock), recent_(config.remembered_execs) {}

void ExecEndpoint::listen() {
  sub_ = bus_.subscribe<exec_request_t>(channel::kExecRequest, [this](const exec_request_t& req) { onRequest(req); });
}

void ExecEndpoint::onRequest(const exec_request_t& req) {
  const std::string name = execName(req.session_id, req.exec_id);
  if (in_flight_ && in_flight_->status.session_id == req.session_id && in_flight_->status.exec_id == req.exec_id) {
    if (in_flight_->held) {
      spdlog::debug("exec {} '{}': repeated while its end is reported; the final status follows", name, req.label);
      return;
    }
    ++stats_.repeated;
    publish(in_flight_->status);
    spdlog::info("exec {} '{}': repeated while running, status re-sent ({}/{} controls)", name, req.label,
                 in_flight_->status.controls_done, in_flight_->status.controls_total);
    return;
  }
  if (const exec_status_t* done = recent_.recall(req.session_id, req.exec_id)) {
    ++stats_.repeated;
    publish(*done);
    spdlog::info("exec {} '{}': already executed, final status re-sent ({}, state {})", name, req.label,
                 execStateName(done->state), done->result_state_id);
    return;
  }
  if (const std::optional<ExecRefusal> no = runner_.admit(req)) return refuse(req, *no);

  InFlight f;
  f.label = req.label;
  f.sender = req.header.sender_id;
  f.start_state_id = runner_.currentStateId();
  f.started = clock_.now();
  f.status.session_id = req.session_id;
  f.status.exec_id = req.exec_id;
  f.status.state = exec_status_t::STATE_RUNNING;
  f.status.controls_done = 0;
  f.status.controls_total = req.num_controls;
  f.status.result_state_id = f.start_state_id;
  in_flight_ = std::move(f);
  last_status_ = in_flight_->started;
  published_done_ = 0;
  ++stats_.accepted;
  runner_.begin(req);
  if (in_flight_ && !in_flight_->held) publish(in_flight_->status);
}

void ExecEndpoint::refuse(const exec_request_t& req, const ExecRefusal& why) {
  publish(refusalOf(req, why.reason, runner_.currentStateId()));
  ++stats_.refused;
  last_refusal_ = fmt::format("{}: {}", req.exec_id, why.reason);
  spdlog::log(config_.refusal_level, "exec {} '{}' from {}: refused: {} ({})", execName(req.session_id, req.exec_id),
              req.label, req.header.sender_id, why.reason, why.detail);
}

void ExecEndpoint::progress(int32_t controls_done, std::optional<int64_t> result_state_id) {
  if (!in_flight_) return;
  in_flight_->status.controls_done = controls_done;
  if (result_state_id) in_flight_->status.result_state_id = *result_state_id;
}

void ExecEndpoint::reportProgress() {
  if (!in_flight_ || in_flight_->held) return;
  const Clock::time_point now = clock_.now();
  const double since = secondsBetween(last_status_, now);
  if ((in_flight_->status.controls_done != published_done_ && since >= config_.status_period_s) ||
      since >= config_.alive_period_s) {
    last_status_ = now;
    published_done_ = in_flight_->status.controls_done;
    publish(in_flight_->status);
  }
}

exec_status_t ExecEndpoint::outcome(int8_t state, const std::string& reason) const {
  exec_status_t s = in_flight_ ? in_flight_->status : exec_status_t{};
  s.state = state;
  s.reason = reason;
  return s;
}

void ExecEndpoint::hold(exec_status_t final_status) {
  if (in_flight_) in_flight_->held = std::move(final_status);
}

void ExecEndpoint::finish(const exec_status_t& final_status, const std::function<void()>& before_publish) {
  recent_.remember(final_status);
  in_flight_.reset();
  if (before_publish) before_publish();
  publish(final_status);
}

void ExecEndpoint::publish(exec_status_t status) { bus_.publish(channel::kExecStatus, status); }

}  // namespace grtc::msg
