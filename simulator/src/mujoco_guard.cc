#include "grtc/sim/mujoco_guard.h"

#include <mujoco/mujoco.h>
#include <spdlog/spdlog.h>

#include <mutex>
#include <stdexcept>
#include <string>

namespace grtc::sim {
namespace {

void onError(const char* msg) { throw std::runtime_error(std::string("MuJoCo error: ") + msg); }
void onWarning(const char* msg) { spdlog::debug("MuJoCo warning: {}", msg); }

}  // namespace

void installMujocoHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = onError;
    mju_user_warning = onWarning;
  });
}

}  // namespace grtc::sim
