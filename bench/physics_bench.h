// `grtc-bench physics`: what the physics settings cost and how accurate they are.
//
// Three figures per setting (BENCHMARKS.md explains how they chose the defaults):
//  - real-time factor of a scripted drive into a 10-object scene, on one core,
//    with the validity checks of every step and restarts from a snapshot after
//    a violation, as the planners use the world;
//  - final-position deviation of 2 s pushes of one object (the paper's two
//    approach poses, and the spread over 30 fingertip glances), and of a push
//    into a cluster, against the same setting at a 1 ms timestep;
//  - how far the base ends from where its integrated twist says, in the
//    cluster push (the planners assume the base goes where it is told).
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "grtc/sim/physics_config.h"
#include "grtc/sim/scene_spec.h"
#include "model_overrides.h"

namespace grtc::bench {

/// The paper's soft contacts (facts.md); MuJoCo's defaults otherwise.
enum class ContactModel { kMujocoDefault, kPaper };

struct PhysicsCase {
  sim::PhysicsConfig physics;
  ContactModel contacts = ContactModel::kMujocoDefault;
};

/// The PhysicsConfig that a case loads scenes with.
sim::PhysicsConfig configFor(const PhysicsCase& c);

struct PhysicsBenchOptions {
  std::string scene_file;        ///< throughput scene; empty: the built-in one
  double sim_seconds = 30.0;     ///< simulated time per throughput repeat
  int repeats = 3;               ///< throughput repeats; the median is reported
  double reference_timestep_s = 0.001;
  /// Applied to every scene this bench loads (model_overrides.h).
  ModelOverrides overrides;
  /// Non-zero: every cylinder of the throughput scene gets a random yaw from
  /// this seed (positions unchanged), as scenes from the world come.
  uint64_t scene_yaw_seed = 0;
  /// Yaw draws per push case for the yaw spread (0 skips it).
  int yaw_draws = 8;
};

/// One scripted push against the reference timestep.
struct PushDeviation {
  std::string name;
  double dev_mm = 0.0;          ///< max over objects of the final planar position error
  std::string violation = "none";  ///< first violation of the run or, prefixed, its reference
  double base_mm = 0.0;         ///< base distance from its integrated twist at the end
  double base_yaw_mrad = 0.0;
};

/// Deviations over a family of pushes (violated pushes counted, not ranked).
struct DeviationSpread {
  int pushes = 0;
  int violated = 0;
  double median_mm = 0.0;
  double max_mm = 0.0;
};

/// A cylinder's yaw is a symmetry: the same pushes with every cylinder at
/// random yaws, against the same setting at yaw 0.
struct YawSpread {
  int runs = 0;             ///< push cases x yaw draws
  double max_mm = 0.0;      ///< worst final planar position difference from yaw 0
  std::string worst_case;   ///< which push gave it
  int new_violations = 0;   ///< runs stopped by a violation that yaw 0 does not have
};

struct PhysicsRow {
  double timestep_s = 0.0;
  std::string integrator;
  std::string contacts;
  int solver_iterations = 0;
  double rtf = 0.0;             ///< simulated s per wall s, median of repeats
  double rtf_cpu = 0.0;         ///< simulated s per CPU s of the thread, same run (less noisy)
  double us_per_step = 0.0;     ///< wall time per physics step, same run
  int restarts = 0;             ///< throughput scripts cut short by a violation
  std::map<std::string, int> restart_reasons;  ///< violation name -> count
  std::vector<PushDeviation> single_pushes;    ///< singlePushCases(), in order
  DeviationSpread glances;                     ///< glanceFamily()
  PushDeviation cluster;                       ///< clusterPushCase()
  YawSpread yaw_spread;                        ///< single pushes and the cluster push
  std::string plane_cylinder;                  ///< "grtc" or "mujoco" (plane_cylinder.h)

  /// The single-push figure: the worst of the single pushes and the median
  /// glance; and whether any of those pushes stopped at a violation.
  double singlePushDevMm() const;
  bool singlePushViolated() const;
};

/// Measures one setting.
PhysicsRow measurePhysics(const PhysicsCase& c, const PhysicsBenchOptions& opt);

/// Timesteps 0.002 ... 0.01 x Euler/implicit x paper/default contacts, the
/// other fields taken from `base`.
std::vector<PhysicsCase> sweepCases(const sim::PhysicsConfig& base);

std::string formatTable(const std::vector<PhysicsRow>& rows);
nlohmann::json toJson(const PhysicsRow& row);

}  // namespace grtc::bench
