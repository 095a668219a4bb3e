#include "grtc/coordinator/enums.h"

#include <fmt/format.h>

#include <array>
#include <utility>

#include "grtc/common/errors.h"

namespace grtc::coordinator {

namespace {
constexpr std::array<std::pair<SessionState, std::string_view>, 8> kStates{{
    {SessionState::kWaiting, "waiting"},
    {SessionState::kGuidance, "guidance"},
    {SessionState::kApproach, "approach"},
    {SessionState::kPush, "push"},
    {SessionState::kReach, "reach"},
    {SessionState::kExecuting, "executing"},
    {SessionState::kSucceeded, "succeeded"},
    {SessionState::kFailed, "failed"},
}};
}  // namespace

std::string_view executorName(ExecutorKind k) { return k == ExecutorKind::kBridge ? "bridge" : "sim"; }

ExecutorKind parseExecutorKind(std::string_view name) {
  if (name == "sim") return ExecutorKind::kSim;
  if (name == "bridge") return ExecutorKind::kBridge;
  throw InputError(fmt::format("--executor: '{}' is neither 'sim' nor 'bridge'", name));
}

std::string_view stateName(SessionState s) {
  for (const auto& [state, name] : kStates)
    if (state == s) return name;
  return "failed";
}

std::optional<SessionState> parseSessionState(std::string_view name) {
  for (const auto& [state, n] : kStates)
    if (n == name) return state;
  return std::nullopt;
}

}  // namespace grtc::coordinator
