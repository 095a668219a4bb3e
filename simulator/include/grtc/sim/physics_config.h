// Physics settings applied to every loaded scene.
//
// Chosen by measurement (`grtc-bench physics`, BENCHMARKS.md): the timestep sets
// the real-time factor, so it is the most important number here. Scene files
// carry the same defaults, but the loader overrides them so that every scene
// and every process simulates alike.
#pragma once

namespace grtc::sim {

struct PhysicsConfig {
  double timestep_s = 0.005;
  enum class Integrator { kEuler, kImplicit } integrator = Integrator::kImplicit;
  int solver_iterations = 30;
  double solver_tolerance = 1e-8;
  /// Overrides every geom's solref/solimp when set (the paper's soft contacts
  /// blow up at 5 ms; MuJoCo's defaults do not).
  bool override_contacts = false;
  double solref[2] = {0.02, 1.0};
  double solimp[5] = {0.9, 0.95, 0.001, 0.5, 2.0};
};

}  // namespace grtc::sim
