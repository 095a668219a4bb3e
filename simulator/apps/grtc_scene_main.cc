// grtc-scene: generate benchmark scenes and draw scenes and plans.
// The work lives in grtc_sim (scene_generator.h, scene_render.h); this file
// parses options, runs one subcommand and maps exceptions to exit codes.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <vector>
#include <fstream>
#include <iostream>
#include <string>

#include "grtc/common/errors.h"
#include "grtc/render3d/headless_gl.h"
#include "grtc/render3d/view3d.h"
#include "grtc/sim/scene.h"
#include "grtc/sim/scene_generator.h"
#include "grtc/sim/scene_render.h"
#include "grtc/sim/world.h"

namespace {

struct GenerateOptions {
  uint64_t seed = 0;
  bool has_seed = false;
  // The command line's defaults: the realistic scenes (scene_generator.h).
  grtc::sim::GeneratorOptions generator = grtc::sim::GeneratorOptions::realistic();
  std::string yaw = "random";
  std::string robot_start = "original";
  bool easy = false;
  std::string out;
};

struct RenderCommand {
  std::string scene;
  std::string out;
  std::string plan;
  std::string title;
  std::string view = "full";
  int bench_frames = 0;
  bool no_shadows = false;
};

void runGenerate(const GenerateOptions& o) {
  if (o.easy == o.has_seed) throw grtc::InputError("generate: give exactly one of --seed N or --easy");
  grtc::sim::GeneratorOptions g = o.generator;
  g.yaw = o.yaw == "zero" ? grtc::sim::YawMode::kZero : grtc::sim::YawMode::kRandom;
  g.robot_start = o.robot_start == "outside" ? grtc::sim::RobotStart::kOutside : grtc::sim::RobotStart::kOriginal;
  const grtc::sim::SceneSpec spec = o.easy ? grtc::sim::easyScene() : grtc::sim::generateScene(o.seed, g);
  {
    std::ofstream out(o.out, std::ios::binary | std::ios::trunc);
    out << grtc::sim::toMjcf(spec);
    if (!out.flush()) throw grtc::InputError(fmt::format("generate: cannot write {}", o.out));
  }
  // Our own output must load; if it does not, that is our bug, not the user's.
  try {
    grtc::sim::Scene::loadFile(o.out);
  } catch (const grtc::InputError& e) {
    throw std::runtime_error(fmt::format("generated scene does not load: {}", e.what()));
  }
  std::cout << o.out << "\n";
}

// The cost of a frame once the context exists (BENCHMARKS.md): draw and read
// back `frames` times, print the median and the back-end on stderr.
void benchFrames(const grtc::sim::World& world, const grtc::render3d::View3dOptions& opts, int frames) {
  const auto gl = grtc::render3d::HeadlessGl::create();
  grtc::render3d::SceneRenderer3d renderer(world.scene(), opts);
  const auto camera = grtc::render3d::Camera3d::shelfFromRobot(world.scene());
  std::vector<double> ms;
  for (int i = 0; i < frames; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    renderer.render(world.data(), camera);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  fmt::print(stderr, "grtc-scene: 3d frame {}x{}{}: median {:.1f} ms over {} frames (min {:.1f}, max {:.1f}) on {}\n",
             opts.width, opts.height, opts.shadows ? "" : " without shadows", ms[ms.size() / 2], frames, ms.front(),
             ms.back(), gl->describe());
}

void runRender(const RenderCommand& o) {
  if (o.view != "3d" && (o.bench_frames > 0 || o.no_shadows))
    throw grtc::InputError("render: --no-shadows and --bench-frames are for --view 3d");
  if (o.view == "3d") {
    if (!o.plan.empty()) throw grtc::InputError("render: --plan is drawn on the top-down views (full, shelf), not 3d");
    grtc::sim::World world(grtc::sim::Scene::loadFile(o.scene));
    grtc::render3d::View3dOptions opts;
    opts.caption = o.title.empty() ? o.scene : o.title;
    opts.shadows = !o.no_shadows;
    if (o.bench_frames > 0) benchFrames(world, opts, o.bench_frames);
    grtc::render3d::renderScene3d(world, o.out, opts);
    std::cout << o.out << "\n";
    return;
  }
  grtc::sim::RenderOptions opts;
  opts.title = o.title.empty() ? o.scene : o.title;
  opts.view = o.view == "shelf" ? grtc::sim::RenderView::shelf() : grtc::sim::RenderView::full();
  grtc::sim::World world(grtc::sim::Scene::loadFile(o.scene));
  if (!o.plan.empty()) opts.path = grtc::sim::readPlanPath(o.plan, world.scene());
  grtc::sim::renderScene(world, o.out, opts);
  std::cout << o.out << "\n";
}

// CLI11 parses "-3" into an unsigned integer by wrapping it around.
const CLI::Validator notNegative(
    [](std::string& value) {
      return value.find('-') == std::string::npos ? std::string() : "must not be negative, got " + value;
    },
    "", "not negative");

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"grtc-scene: generate GRTC shelf scenes and draw scenes and plans (docs/scenes.md)."};
  app.footer(
      "Exit codes:\n"
      "  0  success\n"
      "  2  bad input: an option, file or value was rejected, or no GL context for --view 3d (message on stderr)\n"
      "  3  internal error (a bug: please report it)");
  app.require_subcommand(1);
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return fmt::format("grtc-scene: {} (see --help)\n", e.what());
  });

  GenerateOptions gen;
  CLI::App* generate = app.add_subcommand("generate", "Write a random benchmark scene (or the easy scene) as MJCF");
  CLI::Option* seed_opt =
      generate->add_option("--seed", gen.seed, "Random seed; the same seed gives the same scene everywhere")
          ->check(notNegative);
  using grtc::sim::GeneratorOptions;
  generate->add_option("--objects", gen.generator.num_objects, "Number of objects (obj_0 is the goal)")
      ->check(CLI::Range(grtc::sim::GeneratorRules::kMinObjects, grtc::sim::GeneratorRules::kMaxObjects))
      ->capture_default_str();
  generate->add_option("--yaw", gen.yaw, "Object yaw: random (uniform over the circle) or zero")
      ->check(CLI::IsMember({"random", "zero"}))
      ->capture_default_str();
  generate->add_option("--min-spacing", gen.generator.min_spacing_m,
                       "Smallest centre distance in metres (0.060: neighbours may touch)")
      ->check(CLI::Range(GeneratorOptions::kMinSpacingLowerM, GeneratorOptions::kMinSpacingUpperM))
      ->capture_default_str();
  generate->add_option("--goal-wall-margin", gen.generator.goal_wall_margin_m,
                       "Smallest gap in metres between the goal and the back wall")
      ->check(CLI::Range(0.0, GeneratorOptions::kMarginUpperM))
      ->capture_default_str();
  generate->add_option("--goal-x-min", gen.generator.goal_x_min_m,
                       "Smallest goal centre x in metres (the largest: 1.76 or the back wall limit)")
      ->check(CLI::Range(grtc::sim::GeneratorRules::kOthersXMin, grtc::sim::GeneratorRules::kGoalXMax))
      ->capture_default_str();
  generate->add_option("--robot-start", gen.robot_start,
                       "original: base at the origin, fingertips past the shelf opening; outside: base at "
                       "(-0.22, 0.1315), gripper in front of the shelf")
      ->check(CLI::IsMember({"original", "outside"}))
      ->capture_default_str();
  CLI::Option* easy_opt =
      generate->add_flag("--easy", gen.easy, "Write the fixed easy scene instead (scenes/easy.xml)")->excludes(seed_opt);
  for (const char* name : {"--objects", "--yaw", "--min-spacing", "--goal-wall-margin", "--goal-x-min", "--robot-start"})
    generate->get_option(name)->excludes(easy_opt);
  generate->add_option("--out", gen.out, "Output MJCF file")->required();

  RenderCommand ren;
  CLI::App* render = app.add_subcommand("render", "Draw a scene's start state, optionally with a plan");
  render->add_option("scene", ren.scene, "Scene MJCF file")->required();
  render->add_option("--out", ren.out, "Output picture: .png or .svg (3d: .png)")->required();
  render->add_option("--plan", ren.plan, "Plan file (grtc-plan JSON) to draw over the scene");
  render->add_option("--title", ren.title, "Title (default: the scene path)");
  render->add_option("--view", ren.view,
                     "full: robot and shelf; shelf: shelf and gripper, magnified (both top-down); 3d: MuJoCo's "
                     "perspective view from the robot's side, headless (GRTC_GL=auto|egl|osmesa)")
      ->check(CLI::IsMember({"full", "shelf", "3d"}))
      ->capture_default_str();
  render->add_flag("--no-shadows", ren.no_shadows, "3d: without shadows (cheaper in software GL)");
  render->add_option("--bench-frames", ren.bench_frames, "3d: also draw N frames and print the median cost on stderr")
      ->check(CLI::Range(1, 10000));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints help or the one-line message
    return code == 0 ? grtc::kExitOk : grtc::kExitBadInput;
  }
  try {
    gen.has_seed = seed_opt->count() > 0;
    if (generate->parsed()) runGenerate(gen);
    if (render->parsed()) runRender(ren);
    return grtc::kExitOk;
  } catch (const grtc::InputError& e) {
    std::cerr << "grtc-scene: " << e.what() << "\n";
    return grtc::kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "grtc-scene: internal error: " << e.what() << "\n";
    return grtc::kExitInternal;
  }
}
