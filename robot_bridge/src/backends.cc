#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <map>

#include "grtc/bridge/backend.h"
#include "grtc/common/errors.h"
#include "grtc/messaging/channels.h"
#include "grtc/sim/scene.h"
#include "grtc_msgs/mocap_t.hpp"
#include "grtc_msgs/robot_twist_t.hpp"

namespace grtc::bridge {
namespace {

// ---- sim: a perturbed MuJoCo world in this process ----

class SimBackend : public RobotBackend {
 public:
  explicit SimBackend(Perturbation p) : perturbation_(std::move(p)) { validate(perturbation_); }

  std::string name() const override { return "sim"; }
  bool realTime() const override { return false; }

  void begin(const std::string& mjcf, const std::string& label, const sim::Snapshot& state) override {
    world_ = std::make_unique<SimulatedRealWorld>(mjcf, label, perturbation_);
    const sim::Violation v = world_->reset(state);
    spdlog::info("sim backend: real world of {}: {}{}", label, world_->describe(),
                 v == sim::Violation::kNone ? "" : fmt::format(" (start noise made it {})", sim::violationName(v)));
  }
  bool begun() const override { return world_ != nullptr; }

  void command(const sim::Twist& twist) override { world_->command(twist); }
  std::string advance(double dt_s) override {
    const sim::Violation v = world_->advance(dt_s);
    return v == sim::Violation::kNone ? "" : std::string(sim::violationName(v));
  }
  void halt() override { world_->command({}); }
  std::optional<Observation> observe() override { return world_->observe(); }
  std::optional<bool> goalGraspedTruth() const override { return world_->goalGrasped(); }

 private:
  Perturbation perturbation_;
  std::unique_ptr<SimulatedRealWorld> world_;
};

// ---- lcm: a robot driver and motion capture ----

double yawOf(double qw, double qx, double qy, double qz) {
  return std::atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz));
}

class LcmBackend : public RobotBackend {
 public:
  LcmBackend(msg::Bus& bus, LcmBackendConfig c, const Clock& clock) : bus_(bus), clock_(clock), config_(std::move(c)) {
    requirePositive(config_.mocap_timeout_s, "--mocap-timeout");
    requirePositive(config_.command_valid_s, "--command-valid");
    if (config_.twist_channel.empty() || config_.mocap_channel.empty())
      throw InputError("--twist-channel / --mocap-channel: must not be empty");
    mocap_sub_ = bus_.subscribe<grtc_msgs::mocap_t>(config_.mocap_channel, [this](const auto& m) { onMocap(m); });
  }

  std::string name() const override { return "lcm"; }
  bool realTime() const override { return true; }

  void begin(const std::string& mjcf, const std::string& label, const sim::Snapshot&) override {
    const auto scene = sim::Scene::loadString(mjcf, label);
    objects_.clear();
    for (const auto& o : scene->objects()) objects_.push_back(o.name);
    begun_ = true;
  }
  bool begun() const override { return begun_; }

  void command(const sim::Twist& twist) override {
    held_ = twist;
    publish(false);
  }
  std::string advance(double) override {
    publish(false);  // the driver hears from us every tick, or stops by itself
    return "";
  }
  void halt() override {
    held_ = {};
    publish(true);
  }

  std::optional<Observation> observe() override {
    if (!observationProblem().empty()) return std::nullopt;
    Observation o;
    o.time_s = static_cast<double>(last_->capture_utime) * 1e-6;
    const auto& robot = frame_.at(config_.robot_body);
    o.robot[0] = robot.x, o.robot[1] = robot.y, o.robot[2] = yawOf(robot.qw, robot.qx, robot.qy, robot.qz);
    for (const std::string& n : objects_) o.objects.push_back(frame_.at(n));
    return o;
  }

  std::string observationProblem() const override {
    if (!last_) return "no mocap frame yet on " + config_.mocap_channel;
    const double age = static_cast<double>(clock_.wallUtime() - last_->capture_utime) * 1e-6;
    if (age > config_.mocap_timeout_s) return fmt::format("mocap frame {:.2f} s old", age);
    if (!frame_.count(config_.robot_body)) return "mocap frame without body '" + config_.robot_body + "'";
    for (const std::string& n : objects_)
      if (!frame_.count(n)) return "mocap frame without body '" + n + "'";
    return "";
  }

 private:
  void onMocap(const grtc_msgs::mocap_t& m) {
    if (last_ && m.capture_utime < last_->capture_utime) return;  // late frame
    last_ = m;
    frame_.clear();
    for (int i = 0; i < m.num_bodies; ++i) {
      const auto& p = m.poses[i];
      frame_[m.body_ids[i]] = BodyPose{m.body_ids[i], p[0], p[1], p[2], p[3], p[4], p[5], p[6]};
    }
  }

  void publish(bool stop) {
    // The driver works in the base frame: rotate by the observed yaw (the
    // twist is world-frame, as the planner's).
    double yaw = 0;
    if (const auto it = frame_.find(config_.robot_body); it != frame_.end())
      yaw = yawOf(it->second.qw, it->second.qx, it->second.qy, it->second.qz);
    grtc_msgs::robot_twist_t t;
    t.vx = std::cos(yaw) * held_.vx + std::sin(yaw) * held_.vy;
    t.vy = -std::sin(yaw) * held_.vx + std::cos(yaw) * held_.vy;
    t.wz = held_.wz;
    t.valid_for_s = config_.command_valid_s;
    t.stop = stop;
    bus_.publish(config_.twist_channel, t);
  }

  msg::Bus& bus_;
  const Clock& clock_;
  LcmBackendConfig config_;
  std::vector<std::string> objects_;
  bool begun_ = false;
  sim::Twist held_{};
  std::optional<grtc_msgs::mocap_t> last_;
  std::map<std::string, BodyPose> frame_;
  msg::Subscription mocap_sub_;  ///< last: ends before the rest of the backend
};

}  // namespace

std::unique_ptr<RobotBackend> makeSimBackend(Perturbation perturbation) {
  return std::make_unique<SimBackend>(std::move(perturbation));
}

std::unique_ptr<RobotBackend> makeLcmBackend(msg::Bus& bus, LcmBackendConfig config) {
  return makeLcmBackend(bus, std::move(config), bus.clock());
}

std::unique_ptr<RobotBackend> makeLcmBackend(msg::Bus& bus, LcmBackendConfig config, const Clock& clock) {
  return std::make_unique<LcmBackend>(bus, std::move(config), clock);
}

}  // namespace grtc::bridge
