// Physics settings applied to every loaded scene.
//
// Chosen by measurement (`grtc-bench physics --sweep`, BENCHMARKS.md): the
// timestep sets the real-time factor, so it is the most important number here.
// 8 ms with Euler runs the 10-object bench scene at about 100x real time on one
// core and keeps single-object pushes within about 4 mm of a 1 ms simulation;
// the implicit integrator costs about 1.5x per step and buys no accuracy with
// the stiff explicit base servo (scene_spec.cc). Scene files carry the same
// values, but the loader overrides them so that every scene and every process
// simulates alike.
#pragma once

namespace grtc::sim {

struct PhysicsConfig {
  double timestep_s = 0.008;  ///< divides the 1 s control duration exactly
  enum class Integrator { kEuler, kImplicit } integrator = Integrator::kEuler;
  /// Elliptic: pyramidal pushes deviate up to 3x more (BENCHMARKS.md).
  /// kAsScene keeps the file's <option cone> (the bench uses it to compare).
  enum class Cone { kAsScene, kPyramidal, kElliptic } cone = Cone::kElliptic;
  int solver_iterations = 30;  ///< a cap: Newton takes about 3 per step here
  double solver_tolerance = 1e-8;
  /// Overrides every geom's solref/solimp when set (the paper's soft contacts
  /// blow up from 4 ms; MuJoCo's defaults do not).
  bool override_contacts = false;
  double solref[2] = {0.02, 1.0};
  double solimp[5] = {0.9, 0.95, 0.001, 0.5, 2.0};
};

}  // namespace grtc::sim
