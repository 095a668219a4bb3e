#include "grtc/sim_server/sim_server.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "grtc/common/errors.h"
#include "grtc/messaging/channels.h"
#include "grtc/messaging/convert.h"
#include "grtc/messaging/validate.h"

namespace grtc::sim_server {

using grtc_msgs::exec_request_t;
using grtc_msgs::exec_status_t;
using msg::execName;

namespace {

constexpr const char* kStateFormat = "grtc-sim-state/1";

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

msg::ExecEndpoint::Config endpointConfig(const SimServerConfig& c) {
  msg::ExecEndpoint::Config e;
  e.remembered_execs = c.remembered_execs;
  e.status_period_s = c.status_period_s;
  return e;
}

}  // namespace

ServedScene serveScene(std::string mjcf, std::string label) {
  if (mjcf.size() > msg::MessageLimits::kMaxMjcf)
    throw InputError(fmt::format("scene {}: {} bytes of MJCF, more than the {} a scene_t carries", label, mjcf.size(),
                                 msg::MessageLimits::kMaxMjcf));
  ServedScene s;
  s.scene = sim::Scene::loadString(mjcf, label);
  s.scene_id = msg::sceneIdOf(mjcf);
  s.mjcf = std::move(mjcf);
  s.label = std::move(label);
  return s;
}

ServedScene serveSceneFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("scene {}: cannot open file ({})", path, std::strerror(errno)));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(fmt::format("scene {}: cannot read file", path));
  return serveScene(text.str(), path);
}

void validate(const SimServerConfig& c) {
  auto nonNegative = [](double v, const char* field) {
    if (!std::isfinite(v) || v < 0)
      throw InputError(fmt::format("{}: must be a non-negative number, got {}", field, v));
  };
  nonNegative(c.state_rate_hz, "--state-rate");
  nonNegative(c.scene_period_s, "--scene-period");
  nonNegative(c.state_repeat_s, "state_repeat_s");
  nonNegative(c.pace, "--pace");
  requirePositive(c.max_plan_s, "max_plan_s");
  requirePositive(c.slice_s, "slice_s");
  nonNegative(c.status_period_s, "status_period_s");
  if (c.remembered_execs < 1) throw InputError("remembered_execs: must be at least 1");
  if (c.source.empty()) throw InputError("source: must not be empty");
  if (c.executor != "sim" && c.executor != "bridge")
    throw InputError(fmt::format("--executor: '{}' is neither 'sim' nor 'bridge'", c.executor));
}

SimServer::SimServer(msg::Bus& bus, ServedScene scene, SimServerConfig config)
    : SimServer(bus, std::move(scene), std::move(config), bus.clock()) {}

SimServer::SimServer(msg::Bus& bus, ServedScene scene, SimServerConfig config, const Clock& clock)
    : bus_(bus), clock_(clock), scene_(std::move(scene)), config_(std::move(config)),
      endpoint_(bus, *this, endpointConfig(config_), clock) {
  validate(config_);
  world_ = std::make_unique<sim::World>(scene_.scene);
  scene_msg_.scene_id = scene_.scene_id;
  scene_msg_.name = scene_.label;
  scene_msg_.mjcf = scene_.mjcf;
  committed_ = msg::worldStateOf(*world_, scene_.scene_id, state_id_, config_.source);
  resumed_ = loadStateFile();
  if (!config_.state_file.empty()) saveStateFile(/*throw_on_error=*/true);
  if (config_.executor == "sim") endpoint_.listen();
  subs_.push_back(bus_.subscribe<grtc_msgs::observed_state_t>(
      msg::channel::kObservedState, [this](const grtc_msgs::observed_state_t& m) { onObservedState(m); }));
}

SimServer::~SimServer() = default;

sim::Snapshot SimServer::snapshot() const { return sim::Snapshot(committed_.snapshot.begin(), committed_.snapshot.end()); }

SimServer::Stats SimServer::stats() const {
  Stats s = stats_;
  s.refused = endpoint_.stats().refused;
  s.repeated = endpoint_.stats().repeated;
  return s;
}

void SimServer::start() {
  started_ = true;
  publishScene();
  publishState();
  if (interrupted_) endpoint_.publish(*interrupted_);
  interrupted_.reset();
}

void SimServer::poll(int timeout_ms) {
  const Clock::duration wait = std::clamp<Clock::duration>(step(), Clock::duration::zero(),
                                                           std::chrono::milliseconds(std::max(timeout_ms, 0)));
  bus_.dispatch(wait);  // a transport error is logged by the bus; the caller's loop decides
  step();
}

Clock::time_point SimServer::paceDue() const {
  return after(endpoint_.inFlight()->started, run_->end_s[run_->next] / config_.pace);
}

Clock::duration SimServer::step() {
  if (!started_) start();
  if (run_) advance();
  const Clock::time_point now = clock_.now();
  if (config_.scene_period_s > 0 && now >= next_scene_pub_) publishScene();
  if (config_.state_rate_hz > 0 && now >= next_state_pub_) publishState();

  Clock::time_point next = now + std::chrono::hours(1);
  if (config_.scene_period_s > 0) next = std::min(next, next_scene_pub_);
  if (config_.state_rate_hz > 0) next = std::min(next, next_state_pub_);
  if (run_) next = config_.pace > 0 ? std::min(next, paceDue()) : now;
  return std::max(next - clock_.now(), Clock::duration::zero());
}

void SimServer::publishScene() {
  grtc_msgs::scene_t m = scene_msg_;
  bus_.publish(msg::channel::kScene, m);
  next_scene_pub_ = clock_.now() + seconds(config_.scene_period_s);
}

void SimServer::publishState() {
  grtc_msgs::world_state_t m = committed_;
  bus_.publish(msg::channel::kWorldState, m);
  if (config_.state_rate_hz > 0) next_state_pub_ = clock_.now() + seconds(1.0 / config_.state_rate_hz);
}

void SimServer::commit(const std::string& violation, const std::string& source) {
  ++state_id_;
  committed_ = msg::worldStateOf(*world_, scene_.scene_id, state_id_, source);
  committed_.violation = violation;
  publishState();
  if (config_.state_rate_hz > 0)
    next_state_pub_ = std::min(next_state_pub_, clock_.now() + seconds(config_.state_repeat_s));
  saveStateFile(/*throw_on_error=*/false);
}

// ---- executing (the endpoint's runner) ----

std::optional<msg::ExecRefusal> SimServer::admit(const exec_request_t& req) {
  if (const auto* busy = endpoint_.inFlight())
    return msg::ExecRefusal{"busy", fmt::format("executing {}", execName(busy->status.session_id, busy->status.exec_id))};
  if (req.start_state_id != state_id_)
    return msg::ExecRefusal{"stale_start", fmt::format("start_state_id {}, current state {}", req.start_state_id, state_id_)};
  if (req.num_controls <= 0) return msg::ExecRefusal{"empty_plan", "no controls"};
  if (req.controls.size() != static_cast<size_t>(req.num_controls) ||
      req.durations_s.size() != static_cast<size_t>(req.num_controls))
    return msg::ExecRefusal{"malformed_plan", "array lengths differ from num_controls"};
  double t = 0;
  for (double d : req.durations_s) t += d;
  if (t > config_.max_plan_s)
    return msg::ExecRefusal{"plan_too_long", fmt::format("{:.1f} s of motion, at most {:.1f} s", t, config_.max_plan_s)};
  return std::nullopt;
}

void SimServer::begin(const exec_request_t& req) {
  Run r;
  r.plan = msg::takePlan(req);
  double t = 0;
  for (double d : r.plan.durations_s) r.end_s.push_back(t += d);
  // Exactly what the coordinator re-simulated: the published snapshot, then
  // applyTwist per control (planner::resimulate).
  world_->restore(snapshot());
  spdlog::debug("exec {} '{}': started, {} controls, {:.1f} s of motion, from state {}",
                execName(req.session_id, req.exec_id), req.label, req.num_controls, t, state_id_);
  run_ = std::move(r);
  saveStateFile(/*throw_on_error=*/false);  // records the running execution
}

// The bridge re-sends an observation until it sees it adopted; each is
// adopted once, and only onto the state its execution started from (a late
// one must not overwrite a newer state).
void SimServer::onObservedState(const grtc_msgs::observed_state_t& m) {
  auto ignore = [&](const std::string& why) {
    ++stats_.ignored_observations;
    spdlog::warn("observation {} from {} ({}): ignored: {}", m.observation_id, m.header.sender_id,
                 m.exec_id.empty() ? "at start" : m.exec_id, why);
  };
  if (m.header.sender_id == adopted_sender_ && m.observation_id == adopted_observation_) {
    if (state_id_ == adopted_state_id_) publishState();  // the bridge waits for it
    return;
  }
  if (m.scene_id != scene_.scene_id) return ignore(fmt::format("scene {} is not {}", m.scene_id, scene_.scene_id));
  if (run_) return ignore("an execution is running here");
  if (m.based_on_state_id != state_id_)
    return ignore(fmt::format("based on state {}, the current state is {}", m.based_on_state_id, state_id_));
  const sim::Snapshot before = snapshot();
  try {
    msg::applyObserved(m, *world_);
  } catch (const InputError& e) {
    world_->restore(before);
    return ignore(e.what());
  }
  const sim::Violation v = world_->checkState();
  adopted_sender_ = m.header.sender_id;
  adopted_observation_ = m.observation_id;
  commit(v == sim::Violation::kNone ? "" : std::string(sim::violationName(v)), "observed");
  adopted_state_id_ = state_id_;
  ++stats_.adopted;
  spdlog::info("observation {} from {} ({}): adopted as state {}{}", m.observation_id, m.header.sender_id,
               m.exec_id.empty() ? "at start" : m.exec_id, state_id_,
               committed_.violation.empty() ? "" : " (" + committed_.violation + ")");
}

void SimServer::advance() {
  const size_t n = run_->plan.controls.size();
  const Clock::time_point slice_end = after(clock_.now(), config_.slice_s);
  while (run_->next < n) {
    Run& r = *run_;
    const Clock::time_point now = clock_.now();
    if (config_.pace > 0 ? now < paceDue() : now >= slice_end) break;
    const size_t i = r.next;
    const sim::RolloutResult result = world_->applyTwist(r.plan.controls[i], r.plan.durations_s[i]);
    if (!result.valid()) return finish(exec_status_t::STATE_FAILED, std::string(sim::violationName(result.violation)));
    r.next = i + 1;
    endpoint_.progress(static_cast<int32_t>(r.next));
    if (r.next == n) return finish(exec_status_t::STATE_DONE, "");
    if (config_.pace > 0) {
      // Paced: every control's end is a state of its own, published as it comes.
      commit("");
      endpoint_.progress(static_cast<int32_t>(r.next), state_id_);
    }
  }
  // Progress at most every status_period_s; unchanged progress once a second
  // (a slow paced control still shows the execution alive).
  endpoint_.reportProgress();
}

void SimServer::finish(int8_t state, const std::string& reason) {
  const msg::ExecEndpoint::InFlight e = *endpoint_.inFlight();
  const double motion_s = run_->end_s.back();
  run_.reset();
  exec_status_t s = endpoint_.outcome(state, reason);
  s.result_state_id = state_id_ + 1;
  // Remembered first (the state file keeps it), then the world state, then the status.
  endpoint_.finish(s, [&] { commit(state == exec_status_t::STATE_FAILED ? reason : ""); });
  ++stats_.executed;
  const double took = secondsSince(clock_, e.started);
  const std::string name = execName(s.session_id, s.exec_id);
  if (state == exec_status_t::STATE_DONE) {
    spdlog::info("exec {} '{}': done, {} controls ({:.1f} s of motion) from state {} to state {} in {:.2f} s", name,
                 e.label, s.controls_total, motion_s, e.start_state_id, state_id_, took);
  } else {
    ++stats_.failed;
    spdlog::info("exec {} '{}': failed: {} during control {}/{}, stopped at state {} (from state {})", name, e.label,
                 reason, s.controls_done + 1, s.controls_total, state_id_, e.start_state_id);
  }
}

// ---- state file ------------------------------------------------------------

bool SimServer::loadStateFile() {
  const std::string& path = config_.state_file;
  if (path.empty()) return false;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    spdlog::info("state file {}: none yet, starting from the scene", path);
    return false;
  }
  auto ignore = [&](const std::string& why) {
    spdlog::warn("state file {}: {}; ignored, starting from the scene", path, why);
    return false;
  };
  nlohmann::json j;
  try {
    std::ifstream in(path);
    if (!in) return ignore(fmt::format("cannot open ({})", std::strerror(errno)));
    j = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    return ignore(fmt::format("not JSON ({})", e.what()));
  }
  try {
    if (!j.is_object() || j.value("format", "") != kStateFormat)
      return ignore(fmt::format("not a grtc-sim state file (format is not '{}')", kStateFormat));
    const std::string scene_id = j.at("scene_id").get<std::string>();
    if (scene_id != scene_.scene_id)
      return ignore(fmt::format("scene_id {} is not this scene's {}", scene_id, scene_.scene_id));
    const int64_t state_id = j.at("state_id").get<int64_t>();
    if (state_id < 1 || state_id > (1LL << 50)) return ignore(fmt::format("state_id {} out of range", state_id));
    const std::vector<double> snap = j.at("snapshot").get<std::vector<double>>();
    if (static_cast<int>(snap.size()) != scene_.scene->snapshotSize())
      return ignore(fmt::format("snapshot has {} numbers, the scene needs {}", snap.size(), scene_.scene->snapshotSize()));
    for (double v : snap)
      if (!std::isfinite(v)) return ignore("snapshot holds a non-finite number");
    const std::string violation = j.value("violation", "");
    std::deque<exec_status_t> recent;
    for (const auto& r : j.value("recent_execs", nlohmann::json::array())) {
      exec_status_t s;
      s.session_id = r.at("session_id").get<std::string>();
      s.exec_id = r.at("exec_id").get<std::string>();
      s.state = r.at("state").get<int8_t>();
      s.reason = r.at("reason").get<std::string>();
      s.controls_done = r.at("controls_done").get<int32_t>();
      s.controls_total = r.at("controls_total").get<int32_t>();
      s.result_state_id = r.at("result_state_id").get<int64_t>();
      s.header = {"state-file", 1, clock_.wallUtime()};  // problemIn() checks one; publish() refills it
      if (const std::string why = msg::problemIn(s); !why.empty()) return ignore("recent_execs: " + why);
      recent.push_back(std::move(s));
    }
    // A kill during an execution: it will not be resumed; its retries and
    // whoever waits for it learn so from a final status.
    if (j.contains("running_exec")) {
      const auto& r = j.at("running_exec");
      exec_status_t s;
      s.session_id = r.at("session_id").get<std::string>();
      s.exec_id = r.at("exec_id").get<std::string>();
      s.state = exec_status_t::STATE_FAILED;
      s.reason = "interrupted";
      s.controls_done = r.at("controls_done").get<int32_t>();
      s.controls_total = r.at("controls_total").get<int32_t>();
      s.result_state_id = state_id;
      s.header = {"state-file", 1, clock_.wallUtime()};
      if (const std::string why = msg::problemIn(s); !why.empty()) return ignore("running_exec: " + why);
      recent.push_back(s);
      interrupted_ = s;
    }
    world_->restore(snap);
    state_id_ = state_id;
    committed_ = msg::worldStateOf(*world_, scene_.scene_id, state_id_, config_.source);
    committed_.violation = violation;
    endpoint_.restore(std::move(recent));
  } catch (const std::exception& e) {
    return ignore(fmt::format("malformed ({})", e.what()));
  }
  spdlog::info("state file {}: resumed at state {}{}", path, state_id_,
               committed_.violation.empty() ? "" : " (" + committed_.violation + ")");
  if (interrupted_)
    spdlog::warn("exec {}: interrupted by the restart after {}/{} controls; reported failed ('interrupted')",
                 execName(interrupted_->session_id, interrupted_->exec_id), interrupted_->controls_done,
                 interrupted_->controls_total);
  return true;
}

void SimServer::saveStateFile(bool throw_on_error) {
  const std::string& path = config_.state_file;
  if (path.empty()) return;
  nlohmann::json recent = nlohmann::json::array();
  for (const auto& s : endpoint_.remembered())
    recent.push_back({{"session_id", s.session_id},
                      {"exec_id", s.exec_id},
                      {"state", s.state},
                      {"reason", s.reason},
                      {"controls_done", s.controls_done},
                      {"controls_total", s.controls_total},
                      {"result_state_id", s.result_state_id}});
  nlohmann::json j = {{"format", kStateFormat},
                            {"scene_id", scene_.scene_id},
                            {"scene", scene_.label},
                            {"state_id", state_id_},
                            {"sim_time_s", committed_.sim_time_s},
                            {"violation", committed_.violation},
                            {"snapshot", committed_.snapshot},
                            {"recent_execs", recent}};
  if (const msg::ExecEndpoint::InFlight* e = endpoint_.inFlight())
    j["running_exec"] = {{"session_id", e->status.session_id},
                         {"exec_id", e->status.exec_id},
                         {"controls_done", e->status.controls_done},
                         {"controls_total", e->status.controls_total},
                         {"start_state_id", e->start_state_id}};
  const std::string text = j.dump() + "\n";
  // Written whole to a temporary in the same directory, then renamed over
  // the old file: a reader (or a restart after a kill) sees one or the other.
  const std::string tmp = fmt::format("{}.tmp.{}", path, getpid());
  std::string why;
  if (FILE* f = std::fopen(tmp.c_str(), "wb")) {
    const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size() && std::fflush(f) == 0 &&
                         fsync(fileno(f)) == 0;
    if (!written) why = fmt::format("cannot write {} ({})", tmp, std::strerror(errno));
    if (std::fclose(f) != 0 && why.empty()) why = fmt::format("cannot write {} ({})", tmp, std::strerror(errno));
    if (why.empty() && std::rename(tmp.c_str(), path.c_str()) != 0)
      why = fmt::format("cannot rename {} to it ({})", tmp, std::strerror(errno));
    if (!why.empty()) std::remove(tmp.c_str());
  } else {
    why = fmt::format("cannot create {} ({})", tmp, std::strerror(errno));
  }
  if (why.empty()) return;
  if (throw_on_error) throw InputError(fmt::format("--state-file {}: {}", path, why));
  if (++save_failures_ <= 5 || save_failures_ % 100 == 0)
    spdlog::error("state file {}: {} (#{})", path, why, save_failures_);
}

}  // namespace grtc::sim_server
