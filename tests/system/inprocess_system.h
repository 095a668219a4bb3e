// The whole distributed system in one process, for tests: the state server,
// two workers and (when a test starts one) a coordinator, each on a msg::Bus
// of its own (its own sender id) over one shared in-memory bus (MemoryBus), all
// driven from the test's one loop (handle() from one thread only). The test's own
// bus (test_bus_, sender "test-console") records every session status.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "grtc/coordinator/coordinator.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/memory_bus.h"
#include "grtc/messaging/lcm_bus.h"
#include "grtc/messaging/channels.h"
#include "grtc/sim_server/sim_server.h"
#include "grtc/worker/worker.h"
#include "grtc_msgs/session_status_t.hpp"

namespace grtc::test {

class InProcessSystem : public ::testing::Test {
 protected:
  using Clock = std::chrono::steady_clock;

  /// Starts the server on `scene_file` and two workers; session logs go to a
  /// fresh directory named after `label`, the process and the test.
  void startSystem(const std::string& scene_file, const std::string& label) {
    lcm_ = std::make_shared<msg::MemoryBus>();
    dir_ = std::filesystem::path(testing::TempDir()) /
           (label + "_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
    sim_bus_ = std::make_unique<msg::Bus>(lcm_, "sim-test");
    sim_server::SimServerConfig sim_config;
    sim_config.scene_period_s = 0.5;  // a coordinator started later has the scene sooner
    sim_ = std::make_unique<sim_server::SimServer>(*sim_bus_, sim_server::serveSceneFile(scene_file), sim_config);
    for (const char* id : {"worker-a", "worker-b"}) {
      worker_buses_.push_back(std::make_unique<msg::Bus>(lcm_, id));
      workers_.push_back(std::make_unique<worker::Worker>(*worker_buses_.back(), id));
    }
    test_bus_ = std::make_unique<msg::Bus>(lcm_, "test-console");
    subs_.push_back(test_bus_->subscribe<grtc_msgs::session_status_t>(
        msg::channel::kSessionStatus, [this](const grtc_msgs::session_status_t& s) { statuses_.push_back(s); }));
    sim_->start();
  }

  void TearDown() override {
    // Each component before its bus, every bus before the LCM.
    stopCoordinator();
    workers_.clear();
    worker_buses_.clear();
    sim_.reset();
    sim_bus_.reset();
    test_bus_.reset();
    lcm_.reset();
    std::error_code ec;
    if (!HasFailure()) std::filesystem::remove_all(dir_, ec);
  }

  /// A coordinator on a bus of its own (sender `bus_id`), replacing any before it.
  void startCoordinator(coordinator::CoordinatorConfig config, const std::string& bus_id = "coordinator-test") {
    stopCoordinator();
    coordinator_bus_ = std::make_unique<msg::Bus>(lcm_, bus_id);
    coordinator_ = std::make_unique<coordinator::Coordinator>(*coordinator_bus_, std::move(config));
  }
  void stopCoordinator() {
    coordinator_.reset();
    coordinator_bus_.reset();
  }

  /// One turn of every component: what is on the bus (the handlers of every
  /// Bus run here), then the server's execution slice and every timer.
  void turn() {
    if (lcm_->handle(20) > 0)
      for (int i = 0; i < 50 && lcm_->handle(0) > 0; ++i) {
      }
    sim_->poll(0);
    for (auto& w : workers_) w->tick();
    if (coordinator_) coordinator_->tick();
  }

  bool runUntil(const std::function<bool()>& done, double timeout_s) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (!done()) {
      if (Clock::now() > deadline) return false;
      turn();
    }
    return true;
  }

  /// Runs the session to its end, then a little longer so that its last
  /// status and cancels reach the log. False on the time-out.
  bool runSession(double timeout_s) {
    const bool finished = runUntil([&] { return coordinator_->finished(); }, timeout_s);
    const auto until = Clock::now() + std::chrono::milliseconds(300);
    runUntil([&] { return Clock::now() > until; }, 1);
    return finished;
  }

  std::shared_ptr<msg::MemoryBus> lcm_;
  std::vector<msg::Subscription> subs_;
  std::filesystem::path dir_;
  std::unique_ptr<msg::Bus> sim_bus_, coordinator_bus_, test_bus_;
  std::vector<std::unique_ptr<msg::Bus>> worker_buses_;
  std::unique_ptr<sim_server::SimServer> sim_;
  std::vector<std::unique_ptr<worker::Worker>> workers_;
  std::unique_ptr<coordinator::Coordinator> coordinator_;
  std::vector<grtc_msgs::session_status_t> statuses_;
};

}  // namespace grtc::test
