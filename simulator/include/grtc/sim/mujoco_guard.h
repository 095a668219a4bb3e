// Process-wide MuJoCo error and warning handlers.
//
// MuJoCo's default error handler calls exit(); ours throws, so a tool can report
// the problem and exit with a documented code. Warnings (for example an
// unstable simulation) are counted per mjData by MuJoCo itself; the handler
// only keeps them off stdout.
#pragma once

namespace grtc::sim {

/// Idempotent and thread-safe; called by Scene loading.
void installMujocoHandlers();

}  // namespace grtc::sim
