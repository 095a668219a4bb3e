// `grtc-bench physics`: options, then measurePhysics() per setting.
#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "commands.h"
#include "grtc/sim/plane_cylinder.h"
#include "physics_bench.h"

namespace grtc::bench {
namespace {

struct PhysicsOptions {
  PhysicsBenchOptions bench;
  sim::PhysicsConfig physics;  // defaults: the project's chosen settings
  std::string integrator = physics.integrator == sim::PhysicsConfig::Integrator::kImplicit ? "implicit" : "euler";
  std::string contacts = "default";
  std::vector<double> servo;  // mass, yaw inertia, kv, kv yaw, force, torque
  std::string cone;      // empty: as the scene says
  std::string solver;    // empty: as the scene says
  std::string multiccd;  // empty: as the scene says
  std::string plane_cylinder = "grtc";
  bool sweep = false;
  bool json = false;
};

nlohmann::json overridesJson(const ModelOverrides& m) {
  nlohmann::json j = nlohmann::json::object();
  if (m.servo)
    j["servo"] = {{"mass_kg", m.servo->mass_kg},           {"yaw_inertia", m.servo->yaw_inertia},
                  {"kv_linear", m.servo->kv_linear},       {"kv_yaw", m.servo->kv_yaw},
                  {"force_limit_n", m.servo->force_limit_n}, {"torque_limit_nm", m.servo->torque_limit_nm}};
  if (m.cone) j["cone"] = *m.cone;
  if (m.solver) j["solver"] = *m.solver;
  if (m.multiccd) j["multiccd"] = *m.multiccd;
  return j;
}

void runPhysics(PhysicsOptions o) {
  // Before any scene loads: the choice is process-wide.
  sim::usePlaneCylinderFunction(o.plane_cylinder == "mujoco" ? sim::PlaneCylinderFunction::kMujoco
                                                             : sim::PlaneCylinderFunction::kGrtc);
  if (!o.servo.empty())
    o.bench.overrides.servo = RobotServo{o.servo[0], o.servo[1], o.servo[2], o.servo[3], o.servo[4], o.servo[5]};
  PhysicsCase base{o.physics, o.contacts == "paper" ? ContactModel::kPaper : ContactModel::kMujocoDefault};
  base.physics.integrator = o.integrator == "implicit" ? sim::PhysicsConfig::Integrator::kImplicit
                                                       : sim::PhysicsConfig::Integrator::kEuler;
  if (!o.cone.empty()) {
    o.bench.overrides.cone = o.cone;
    base.physics.cone = sim::PhysicsConfig::Cone::kAsScene;  // the edited file decides
  }
  if (!o.solver.empty()) o.bench.overrides.solver = o.solver;
  if (!o.multiccd.empty()) o.bench.overrides.multiccd = o.multiccd == "on";
  const std::vector<PhysicsCase> cases = o.sweep ? sweepCases(base.physics) : std::vector<PhysicsCase>{base};
  std::vector<PhysicsRow> rows;
  for (const PhysicsCase& c : cases) {
    rows.push_back(measurePhysics(c, o.bench));
    if (!o.json && o.sweep) std::cerr << "." << std::flush;  // a sweep takes a minute
  }
  if (!o.json && o.sweep) std::cerr << "\n";
  const std::string scene = o.bench.scene_file.empty() ? "built-in bench_clutter10" : o.bench.scene_file;
  if (o.json) {
    nlohmann::json j = {{"command", "physics"},
                        {"scene", scene},
                        {"sim_seconds", o.bench.sim_seconds},
                        {"repeats", o.bench.repeats},
                        {"reference_timestep_s", o.bench.reference_timestep_s},
                        {"scene_yaw_seed", o.bench.scene_yaw_seed},
                        {"yaw_draws", o.bench.yaw_draws},
                        {"overrides", overridesJson(o.bench.overrides)},
                        {"rows", nlohmann::json::array()}};
    for (const PhysicsRow& r : rows) j["rows"].push_back(toJson(r));
    std::cout << j.dump(2) << "\n";
    return;
  }
  fmt::print("scene: {}{}; throughput: median of {} x {} s simulated; deviations vs {} ms; "
             "plane-cylinder contacts: {}\n",
             scene, o.bench.scene_yaw_seed ? fmt::format(" (cylinder yaws from seed {})", o.bench.scene_yaw_seed) : "",
             o.bench.repeats, o.bench.sim_seconds, 1e3 * o.bench.reference_timestep_s, o.plane_cylinder);
  fmt::print("{}", formatTable(rows));
}

}  // namespace

void addPhysicsCommand(CLI::App& app) {
  auto opts = std::make_shared<PhysicsOptions>();
  CLI::App* cmd = app.add_subcommand(
      "physics",
      "Real-time factor, push accuracy and base tracking of the physics settings.\n"
      "Throughput: a scripted drive into a 10-object scene on one core. Accuracy: final\n"
      "object positions after scripted 2 s pushes (single objects, 30 fingertip glances,\n"
      "a cluster) against the same setting at 1 ms. See BENCHMARKS.md.");
  cmd->add_option("--scene", opts->bench.scene_file, "MJCF scene for the throughput figure (default: built-in)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--timestep", opts->physics.timestep_s, "physics timestep, s")
      ->capture_default_str()
      ->check(CLI::Range(1e-4, 0.05));
  cmd->add_option("--seconds", opts->bench.sim_seconds, "simulated seconds per throughput repeat")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--repeats", opts->bench.repeats, "throughput repeats (median reported)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  cmd->add_option("--integrator", opts->integrator, "euler or implicit")
      ->capture_default_str()
      ->check(CLI::IsMember({"euler", "implicit"}));
  cmd->add_option("--contacts", opts->contacts,
                  "contact softness: paper (solref 0.02 1, solimp 0.1 0.1 0.001 0.5 2) or default (MuJoCo's)")
      ->capture_default_str()
      ->check(CLI::IsMember({"paper", "default"}));
  cmd->add_option("--iterations", opts->physics.solver_iterations, "solver iterations")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--tolerance", opts->physics.solver_tolerance, "solver tolerance")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--reference-timestep", opts->bench.reference_timestep_s, "timestep of the accuracy reference, s")
      ->capture_default_str()
      ->check(CLI::Range(1e-5, 0.01));
  cmd->add_option("--servo", opts->servo,
                  "replace the robot's inertia and base servos: MASS_KG YAW_INERTIA KV_N_PER_MPS "
                  "KV_YAW FORCE_LIMIT_N TORQUE_LIMIT_NM (default: as the scene writes them)")
      ->expected(6)
      ->check(CLI::PositiveNumber);
  cmd->add_option("--cone", opts->cone, "friction cone (default: as the scene says)")
      ->check(CLI::IsMember({"pyramidal", "elliptic"}));
  cmd->add_option("--solver", opts->solver, "constraint solver (default: as the scene says)")
      ->check(CLI::IsMember({"Newton", "CG", "PGS"}));
  cmd->add_option("--multiccd", opts->multiccd, "multi-point convex collisions (default: as the scene says)")
      ->check(CLI::IsMember({"on", "off"}));
  cmd->add_option("--yaw-seed", opts->bench.scene_yaw_seed,
                  "give every cylinder of the throughput scene a random yaw from this seed (0: as the file)")
      ->capture_default_str();
  cmd->add_option("--yaw-draws", opts->bench.yaw_draws,
                  "random-yaw repeats of each push for the yaw spread (0: skip)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100));
  cmd->add_option("--plane-cylinder", opts->plane_cylinder,
                  "plane-cylinder contact function: grtc (ours, yaw-invariant) or mujoco (2.2.2's own)")
      ->capture_default_str()
      ->check(CLI::IsMember({"grtc", "mujoco"}));
  cmd->add_flag("--sweep", opts->sweep,
                "timesteps 2, 4, 5, 8, 10 ms x euler/implicit x paper/default contacts");
  cmd->add_flag("--json", opts->json, "one JSON object on stdout instead of the table");
  cmd->callback([opts] { runPhysics(*opts); });
}

}  // namespace grtc::bench
