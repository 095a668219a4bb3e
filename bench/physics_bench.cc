#include "physics_bench.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <memory>
#include <numbers>
#include <random>
#include <sstream>

#include "bench_scenes.h"
#include "grtc/common/errors.h"
#include "grtc/sim/plane_cylinder.h"
#include "grtc/sim/scene.h"
#include "grtc/sim/world.h"

namespace grtc::bench {
namespace {

using sim::PhysicsConfig;
using sim::Scene;
using sim::World;

const char* integratorName(PhysicsConfig::Integrator i) {
  return i == PhysicsConfig::Integrator::kImplicit ? "implicit" : "euler";
}
const char* contactName(ContactModel c) { return c == ContactModel::kPaper ? "paper" : "default"; }

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("scene {}: cannot open file", path));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::shared_ptr<const Scene> loadXml(const std::string& xml, const std::string& label,
                                     const PhysicsConfig& cfg, const PhysicsBenchOptions& opt,
                                     const sim::ModelEdit& edit = {}) {
  return Scene::loadString(opt.overrides.empty() ? xml : withOverrides(xml, opt.overrides, label), label, cfg,
                           edit);
}

std::shared_ptr<const Scene> loadSpec(const sim::SceneSpec& spec, const PhysicsConfig& cfg,
                                      const PhysicsBenchOptions& opt) {
  return loadXml(sim::toMjcf(spec), spec.model_name, cfg, opt);
}

// Yaws from a seeded stream: top 53 bits of each draw, identical everywhere.
class YawStream {
 public:
  explicit YawStream(uint64_t seed) : engine_(seed) {}
  double next() {
    return std::numbers::pi * (2.0 * static_cast<double>(engine_() >> 11) * 0x1.0p-53 - 1.0);
  }

 private:
  std::mt19937_64 engine_;
};

// Every cylinder's start orientation turned by a random yaw about world z
// (qpos0 is what mj_resetData starts from).
void randomizeCylinderYaws(mjModel* m, uint64_t seed) {
  YawStream yaws(seed);
  for (int b = 1; b < m->nbody; ++b) {
    if (m->body_jntnum[b] != 1 || m->jnt_type[m->body_jntadr[b]] != mjJNT_FREE) continue;
    if (m->geom_type[m->body_geomadr[b]] != mjGEOM_CYLINDER) continue;
    mjtNum* q = m->qpos0 + m->jnt_qposadr[m->body_jntadr[b]] + 3;
    const double yaw = yaws.next();
    const mjtNum turn[4] = {std::cos(0.5 * yaw), 0, 0, std::sin(0.5 * yaw)};
    mjtNum turned[4];
    mju_mulQuat(turned, turn, q);
    mju_copy4(q, turned);
  }
}

// Where a scripted push ends, and where the base should have ended.
struct ScriptOutcome {
  std::vector<Pose2> objects;
  Pose2 base, base_commanded;
  sim::Violation violation = sim::Violation::kNone;
};

ScriptOutcome runScript(std::shared_ptr<const Scene> scene, const std::vector<TimedTwist>& script) {
  World world(std::move(scene));
  ScriptOutcome out;
  out.base_commanded = world.robotPose();
  const double dt = world.model()->opt.timestep;
  for (const TimedTwist& tt : script) {
    const sim::RolloutResult r = world.applyTwist(tt.twist, tt.duration_s);
    // The twist is world-frame, so it integrates axis by axis.
    out.base_commanded.x += tt.twist.vx * r.steps * dt;
    out.base_commanded.y += tt.twist.vy * r.steps * dt;
    out.base_commanded.yaw += tt.twist.wz * r.steps * dt;
    if (!r.valid()) {
      out.violation = r.violation;
      break;
    }
  }
  for (int i = 0; i < static_cast<int>(world.scene().objects().size()); ++i)
    out.objects.push_back(world.objectPose(i));
  out.base = world.robotPose();
  return out;
}

PushDeviation measurePush(const PushCase& push, const PhysicsConfig& cfg, const PhysicsConfig& ref_cfg,
                          const PhysicsBenchOptions& opt) {
  const ScriptOutcome run = runScript(loadSpec(push.spec, cfg, opt), push.script);
  const ScriptOutcome ref = runScript(loadSpec(push.spec, ref_cfg, opt), push.script);
  PushDeviation d;
  d.name = push.name;
  for (size_t i = 0; i < run.objects.size(); ++i)
    d.dev_mm = std::max(d.dev_mm, 1e3 * std::hypot(run.objects[i].x - ref.objects[i].x,
                                                   run.objects[i].y - ref.objects[i].y));
  if (run.violation != sim::Violation::kNone)
    d.violation = sim::violationName(run.violation);
  else if (ref.violation != sim::Violation::kNone)
    d.violation = "reference:" + std::string(sim::violationName(ref.violation));
  d.base_mm = 1e3 * std::hypot(run.base.x - run.base_commanded.x, run.base.y - run.base_commanded.y);
  d.base_yaw_mrad = 1e3 * std::abs(run.base.yaw - run.base_commanded.yaw);
  return d;
}

DeviationSpread measureSpread(const std::vector<PushCase>& pushes, const PhysicsConfig& cfg,
                              const PhysicsConfig& ref_cfg, const PhysicsBenchOptions& opt) {
  DeviationSpread spread;
  std::vector<double> devs;
  for (const PushCase& p : pushes) {
    const PushDeviation d = measurePush(p, cfg, ref_cfg, opt);
    ++spread.pushes;
    if (d.violation != "none")
      ++spread.violated;
    else
      devs.push_back(d.dev_mm);
  }
  std::sort(devs.begin(), devs.end());
  if (!devs.empty()) {
    spread.median_mm = devs[devs.size() / 2];
    spread.max_mm = devs.back();
  }
  return spread;
}

YawSpread measureYawSpread(const std::vector<PushCase>& pushes, const PhysicsConfig& cfg,
                           const PhysicsBenchOptions& opt) {
  YawSpread spread;
  for (size_t c = 0; c < pushes.size(); ++c) {
    const ScriptOutcome at_zero = runScript(loadSpec(pushes[c].spec, cfg, opt), pushes[c].script);
    for (int draw = 0; draw < opt.yaw_draws; ++draw) {
      PushCase yawed = pushes[c];
      YawStream yaws(1000 * (c + 1) + static_cast<uint64_t>(draw));
      for (sim::ObjectSpec& o : yawed.spec.objects) o.yaw = yaws.next();
      const ScriptOutcome run = runScript(loadSpec(yawed.spec, cfg, opt), yawed.script);
      ++spread.runs;
      if (run.violation != sim::Violation::kNone && at_zero.violation == sim::Violation::kNone)
        ++spread.new_violations;
      for (size_t i = 0; i < run.objects.size(); ++i) {
        const double mm = 1e3 * std::hypot(run.objects[i].x - at_zero.objects[i].x,
                                           run.objects[i].y - at_zero.objects[i].y);
        if (mm > spread.max_mm) {
          spread.max_mm = mm;
          spread.worst_case = pushes[c].name;
        }
      }
    }
  }
  return spread;
}

double threadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Throughput {
  double rtf = 0.0;
  double rtf_cpu = 0.0;
  double us_per_step = 0.0;
  int restarts = 0;
  std::map<std::string, int> reasons;
};

// Runs the clutter script over and over from one start snapshot until
// `sim_seconds` of physics have been simulated; a violation restarts it.
Throughput measureThroughput(std::shared_ptr<const Scene> scene, double sim_seconds) {
  World world(std::move(scene));
  placeNearClutter(world);
  const sim::Snapshot start = world.snapshot();
  const std::vector<TimedTwist> script = clutterScript();
  const double dt = world.model()->opt.timestep;
  long long steps = 0;
  Throughput t;
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = threadCpuSeconds();
  while (steps * dt < sim_seconds) {
    for (const TimedTwist& tt : script) {
      const sim::RolloutResult r = world.applyTwist(tt.twist, tt.duration_s);
      steps += r.steps;
      if (!r.valid()) {
        ++t.restarts;
        ++t.reasons[std::string(sim::violationName(r.violation))];
        break;
      }
    }
    world.restore(start);
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  t.rtf = steps * dt / wall_s;
  t.rtf_cpu = steps * dt / (threadCpuSeconds() - cpu0);
  t.us_per_step = 1e6 * wall_s / static_cast<double>(steps);
  return t;
}

}  // namespace

PhysicsConfig configFor(const PhysicsCase& c) {
  PhysicsConfig cfg = c.physics;
  // Written out in both cases, so a scene file's own contact softness never
  // leaks into a comparison.
  cfg.override_contacts = true;
  const double solimp_paper[5] = {0.1, 0.1, 0.001, 0.5, 2.0};
  const double solimp_default[5] = {0.9, 0.95, 0.001, 0.5, 2.0};
  const double* solimp = c.contacts == ContactModel::kPaper ? solimp_paper : solimp_default;
  cfg.solref[0] = 0.02;
  cfg.solref[1] = 1.0;
  std::copy(solimp, solimp + 5, cfg.solimp);
  return cfg;
}

PhysicsRow measurePhysics(const PhysicsCase& c, const PhysicsBenchOptions& opt) {
  const PhysicsConfig cfg = configFor(c);
  PhysicsConfig ref_cfg = cfg;
  ref_cfg.timestep_s = opt.reference_timestep_s;

  PhysicsRow row;
  row.timestep_s = cfg.timestep_s;
  row.integrator = integratorName(cfg.integrator);
  row.contacts = contactName(c.contacts);
  row.solver_iterations = cfg.solver_iterations;

  row.plane_cylinder = sim::planeCylinderFunction() == sim::PlaneCylinderFunction::kGrtc ? "grtc" : "mujoco";
  sim::ModelEdit yawed;
  if (opt.scene_yaw_seed != 0) yawed = [seed = opt.scene_yaw_seed](mjModel* m) { randomizeCylinderYaws(m, seed); };
  const sim::SceneSpec builtin = clutterSpec();
  const auto clutter = opt.scene_file.empty()
                           ? loadXml(sim::toMjcf(builtin), builtin.model_name, cfg, opt, yawed)
                           : loadXml(readText(opt.scene_file), opt.scene_file, cfg, opt, yawed);
  std::vector<Throughput> runs;
  for (int i = 0; i < std::max(1, opt.repeats); ++i) runs.push_back(measureThroughput(clutter, opt.sim_seconds));
  std::sort(runs.begin(), runs.end(), [](const Throughput& a, const Throughput& b) { return a.rtf < b.rtf; });
  const Throughput& median = runs[runs.size() / 2];
  row.rtf = median.rtf;
  row.rtf_cpu = median.rtf_cpu;
  row.us_per_step = median.us_per_step;
  row.restarts = median.restarts;
  row.restart_reasons = median.reasons;

  for (const PushCase& p : singlePushCases()) row.single_pushes.push_back(measurePush(p, cfg, ref_cfg, opt));
  row.cluster = measurePush(clusterPushCase(), cfg, ref_cfg, opt);
  row.glances = measureSpread(glanceFamily(), cfg, ref_cfg, opt);
  std::vector<PushCase> yaw_cases = singlePushCases();
  yaw_cases.push_back(clusterPushCase());
  if (opt.yaw_draws > 0) row.yaw_spread = measureYawSpread(yaw_cases, cfg, opt);
  return row;
}

double PhysicsRow::singlePushDevMm() const {
  double worst = glances.median_mm;
  for (const PushDeviation& p : single_pushes) worst = std::max(worst, p.dev_mm);
  return worst;
}

bool PhysicsRow::singlePushViolated() const {
  return glances.violated > 0 || std::any_of(single_pushes.begin(), single_pushes.end(), [](const PushDeviation& p) {
           return p.violation != "none";
         });
}

std::vector<PhysicsCase> sweepCases(const PhysicsConfig& base) {
  std::vector<PhysicsCase> cases;
  for (double dt : {0.002, 0.004, 0.005, 0.008, 0.01})
    for (auto integ : {PhysicsConfig::Integrator::kEuler, PhysicsConfig::Integrator::kImplicit})
      for (auto contacts : {ContactModel::kPaper, ContactModel::kMujocoDefault}) {
        PhysicsCase c{base, contacts};
        c.physics.timestep_s = dt;
        c.physics.integrator = integ;
        cases.push_back(c);
      }
  return cases;
}

std::string formatTable(const std::vector<PhysicsRow>& rows) {
  std::string out = fmt::format("{:>6} {:>8} {:>8} {:>4} {:>7} {:>7} {:>7} {:>8} {:>9} {:>10} {:>7}", "dt_ms",
                                "integr.", "contacts", "iter", "RTF", "RTF_cpu", "us/step", "restarts",
                                "single_mm", "cluster_mm", "base_mm");
  out += fmt::format(" {:>10} {:>10} {:>7} {:>8}\n", "glance_med", "glance_max", "yaw_mm", "yaw_viol");
  bool flagged = false;
  // A push cut short by a violation has no meaningful deviation: flag it.
  auto dev = [&flagged](double mm, bool violated) {
    flagged = flagged || violated;
    return violated ? fmt::format("{:.1f}!", mm) : fmt::format("{:.2f}", mm);
  };
  for (const PhysicsRow& r : rows) {
    out += fmt::format("{:>6.1f} {:>8} {:>8} {:>4} {:>7.1f} {:>7.1f} {:>7.1f} {:>8} {:>9} {:>10} {:>7.2f}",
                       1e3 * r.timestep_s, r.integrator, r.contacts, r.solver_iterations, r.rtf,
                       r.rtf_cpu, r.us_per_step, r.restarts, dev(r.singlePushDevMm(), r.singlePushViolated()),
                       dev(r.cluster.dev_mm, r.cluster.violation != "none"), r.cluster.base_mm);
    out += fmt::format(" {:>10} {:>10} {:>7.2f} {:>8}\n", dev(r.glances.median_mm, r.glances.violated > 0),
                       fmt::format("{:.1f}", r.glances.max_mm), r.yaw_spread.max_mm,
                       fmt::format("{}/{}", r.yaw_spread.new_violations, r.yaw_spread.runs));
  }
  out += "single_mm: worst of in_hand, side and the glance median; base_mm: cluster push\n";
  out += "yaw_mm: worst final position difference of the single and cluster pushes with random\n"
         "cylinder yaws from the same pushes at yaw 0; yaw_viol: of those runs, stopped by a\n"
         "violation that yaw 0 does not have\n";
  if (flagged) out += "! = a push stopped at a validity violation (--json names it)\n";
  return out;
}

nlohmann::json toJson(const PushDeviation& p) {
  return {{"name", p.name},
          {"dev_mm", p.dev_mm},
          {"violation", p.violation},
          {"base_mm", p.base_mm},
          {"base_yaw_mrad", p.base_yaw_mrad}};
}

nlohmann::json toJson(const PhysicsRow& r) {
  nlohmann::json singles = nlohmann::json::array();
  for (const PushDeviation& p : r.single_pushes) singles.push_back(toJson(p));
  nlohmann::json j = {{"timestep_s", r.timestep_s},
          {"integrator", r.integrator},
          {"contacts", r.contacts},
          {"solver_iterations", r.solver_iterations},
          {"rtf", r.rtf},
          {"rtf_cpu", r.rtf_cpu},
          {"us_per_step", r.us_per_step},
          {"restarts", r.restarts},
          {"restart_reasons", r.restart_reasons},
          {"single_push_dev_mm", r.singlePushDevMm()},
          {"single_pushes", singles},
          {"cluster_dev_mm", r.cluster.dev_mm},
          {"cluster", toJson(r.cluster)},
          {"base_tracking_mm", r.cluster.base_mm}};
  j["plane_cylinder"] = r.plane_cylinder;
  j["yaw_spread"] = {{"runs", r.yaw_spread.runs},
                     {"max_mm", r.yaw_spread.max_mm},
                     {"worst_case", r.yaw_spread.worst_case},
                     {"new_violations", r.yaw_spread.new_violations}};
  j["glances"] = {{"pushes", r.glances.pushes},
                  {"violated", r.glances.violated},
                  {"median_mm", r.glances.median_mm},
                  {"max_mm", r.glances.max_mm}};
  return j;
}

}  // namespace grtc::bench
