// Scene files: the bundled scenes load, bad ones are rejected with a useful
// message; the generator is deterministic and follows its rules; pictures
// and plan overlays are written.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "grtc/common/errors.h"
#include "grtc/sim/scene.h"
#include "grtc/sim/scene_generator.h"
#include "grtc/sim/scene_render.h"
#include "grtc/sim/world.h"

namespace grtc::sim {
namespace {

namespace fs = std::filesystem;

const fs::path kScenes = fs::path(GRTC_SOURCE_DIR) / "scenes";

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path writeTemp(const std::string& name, const std::string& text) {
  const fs::path p = fs::path(testing::TempDir()) / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

/// The message of the InputError that loading `path` throws ("" if none).
std::string loadError(const fs::path& path) {
  try {
    Scene::loadFile(path.string());
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

/// Writes `xml` with `from` replaced by `to` (which must occur) and returns the load error.
std::string loadErrorAfterEdit(const std::string& file, std::string xml, const std::string& from,
                               const std::string& to) {
  const size_t at = xml.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) xml.replace(at, from.size(), to);
  return loadError(writeTemp(file, xml));
}

double distance(const Pose2& a, const Pose2& b) { return std::hypot(a.x - b.x, a.y - b.y); }

/// True when some non-goal object of the loaded world blocks the straight reach.
bool someObjectBlocksReach(const World& w) {
  const Pose2 start = w.gripperPose();
  const Pose2 goal = w.objectPose(w.scene().goalIndex());
  const ReachCorridor corridor(start.x, start.y, goal.x, goal.y);
  for (size_t i = 0; i < w.scene().objects().size(); ++i) {
    const Pose2 p = w.objectPose(int(i));
    if (int(i) != w.scene().goalIndex() && corridor.blocks(p.x, p.y, w.scene().objects()[i].footprint_radius_m))
      return true;
  }
  return false;
}

/// Names of robot and object geoms in contact (or penetrating) in the world's current state.
std::vector<std::string> robotObjectContacts(World& w) {
  mj_forward(w.model(), w.data());
  std::vector<std::string> found;
  for (int c = 0; c < w.data()->ncon; ++c) {
    const mjContact& con = w.data()->contact[c];
    const GeomRole r1 = w.scene().geomRole(con.geom1), r2 = w.scene().geomRole(con.geom2);
    const bool robot_object = (r1 == GeomRole::kRobot && r2 == GeomRole::kObject) ||
                              (r2 == GeomRole::kRobot && r1 == GeomRole::kObject);
    if (robot_object && con.dist < 0)
      found.push_back(fmt::format("{} / {}", mj_id2name(w.model(), mjOBJ_GEOM, con.geom1),
                                  mj_id2name(w.model(), mjOBJ_GEOM, con.geom2)));
  }
  return found;
}

/// Smallest centre distance between two objects of the loaded world.
double closestPair(const World& w) {
  double best = 1e9;
  const int n = static_cast<int>(w.scene().objects().size());
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) best = std::min(best, distance(w.objectPose(i), w.objectPose(j)));
  return best;
}

/// Gap between the goal's surface and the back wall's inner face.
double goalGapToBackWall(const World& w) {
  return ShelfDims::kInteriorXMax - ShelfDims::kCylinderRadius - w.objectPose(w.scene().goalIndex()).x;
}

/// The message of the InputError that generating with `o` throws ("" if none).
std::string generatorError(const GeneratorOptions& o) {
  try {
    generateScene(1, o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// ---- Bundled scenes -------------------------------------------------------

std::vector<fs::path> xmlFilesIn(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().extension() == ".xml") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(SceneFiles, EveryBenchSceneLoadsWithTenObjectsAndTheGoalAtTheBack) {
  int count = 0;
  for (const fs::path& file : xmlFilesIn(kScenes / "bench")) {
    ++count;
    SCOPED_TRACE(file.string());
    World w(Scene::loadFile(file.string()));
    EXPECT_EQ(w.scene().objects().size(), 10u);
    EXPECT_EQ(w.scene().goal().name, "obj_0");
    const Pose2 goal = w.objectPose(w.scene().goalIndex());
    EXPECT_GE(goal.x, GeneratorRules::kGoalXMin);
    EXPECT_LE(goal.x, GeneratorRules::kGoalXMax);
    EXPECT_TRUE(someObjectBlocksReach(w));
    EXPECT_EQ(w.checkState(), Violation::kNone);
  }
  EXPECT_EQ(count, 10);
}

TEST(SceneFiles, BenchObjectLayoutsAreWhatTheGeneratorDraws) {
  // A cross-machine determinism check: these files were generated elsewhere.
  for (int seed = 1; seed <= 10; ++seed) {
    const fs::path file = kScenes / "bench" / fmt::format("scene_{:02d}.xml", seed);
    SCOPED_TRACE(file.string());
    const SceneSpec spec = generateScene(seed, 10);
    World w(Scene::loadFile(file.string()));
    ASSERT_EQ(w.scene().objects().size(), spec.objects.size());
    for (size_t i = 0; i < spec.objects.size(); ++i) {
      EXPECT_EQ(w.scene().objects()[i].name, spec.objects[i].name);
      EXPECT_EQ(w.objectPose(int(i)).x, spec.objects[i].x);  // exact: 0.1 mm grid, printed in full
      EXPECT_EQ(w.objectPose(int(i)).y, spec.objects[i].y);
    }
  }
}

TEST(SceneFiles, BundledScenesAreUpToDateWithTheSceneWriter) {
  // Fails after a change to the robot or shelf model in scene_spec.cc: the
  // bundled scenes would simulate a stale robot. Regenerate them with the
  // commands in scenes/README.md.
  for (int seed = 1; seed <= 10; ++seed) {
    const fs::path file = kScenes / "bench" / fmt::format("scene_{:02d}.xml", seed);
    EXPECT_TRUE(readText(file) == toMjcf(generateScene(seed, 10))) << file << " is stale";
  }
  EXPECT_TRUE(readText(kScenes / "easy.xml") == toMjcf(easyScene())) << "scenes/easy.xml is stale";
}

TEST(SceneFiles, BenchRealScenesAreWhatTheirCommandsDraw) {
  // scenes/bench_real/README.md: scene_NN.xml is `grtc-scene generate --seed 101+NN` with the
  // realistic options (the grtc-scene defaults, spelled out there).
  for (int n = 1; n <= 10; ++n) {
    const fs::path file = kScenes / "bench_real" / fmt::format("scene_{:02d}.xml", n);
    SCOPED_TRACE(file.string());
    EXPECT_TRUE(readText(file) == toMjcf(generateScene(101 + n, GeneratorOptions::realistic(10))))
        << file << " is stale: regenerate with the loop in scenes/bench_real/README.md";
  }
}

TEST(SceneFiles, EveryBenchRealSceneLoadsAsTheRealWorldGivesIt) {
  int count = 0, goals_within_1cm = 0, touching = 0;
  for (const fs::path& file : xmlFilesIn(kScenes / "bench_real")) {
    ++count;
    SCOPED_TRACE(file.string());
    World w(Scene::loadFile(file.string()));
    EXPECT_EQ(w.scene().objects().size(), 10u);
    EXPECT_EQ(w.scene().goal().name, "obj_0");
    EXPECT_EQ(w.checkState(), Violation::kNone);
    EXPECT_TRUE(someObjectBlocksReach(w));
    EXPECT_TRUE(robotObjectContacts(w).empty()) << robotObjectContacts(w)[0];
    const Pose2 base = w.robotPose(), grip = w.gripperPose();
    EXPECT_NEAR(base.x, 0.0, 1e-9);
    EXPECT_NEAR(base.y, 0.0, 1e-9);
    EXPECT_NEAR(base.yaw, 0.0, 1e-9);
    EXPECT_NEAR(grip.x, RobotDims::kGripperX, 1e-9);
    EXPECT_NEAR(grip.y, RobotDims::kGripperY, 1e-9);
    const double gap = goalGapToBackWall(w), closest = closestPair(w);
    EXPECT_GE(gap, 0.002 - 1e-9);
    EXPECT_GE(closest, GeneratorOptions::kMinSpacingLowerM - 1e-12);
    goals_within_1cm += gap <= 0.010;
    touching += closest <= 0.0605;
  }
  EXPECT_EQ(count, 10);
  EXPECT_GE(goals_within_1cm, 3);  // the README's table
  EXPECT_GE(touching, 1);
}

TEST(SceneFiles, EasySceneHasTheGoalStraightAheadAndNothingInTheWay) {
  World w(Scene::loadFile((kScenes / "easy.xml").string()));
  const Pose2 grip = w.gripperPose();
  const Pose2 goal = w.objectPose(w.scene().goalIndex());
  EXPECT_NEAR(goal.x - grip.x, 0.35, 1e-3);
  EXPECT_NEAR(goal.y, grip.y, 1e-3);
  EXPECT_FALSE(someObjectBlocksReach(w));
  EXPECT_EQ(w.scene().objects().size(), 4u);
}

// ---- Bad scenes: InputError naming the file and the problem --------------

class BadScene : public testing::Test {
 protected:
  const std::string good_ = toMjcf(easyScene());
};

TEST_F(BadScene, MissingFile) {
  const std::string msg = loadError("/nonexistent/dir/scene.xml");
  EXPECT_NE(msg.find("/nonexistent/dir/scene.xml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("cannot open"), std::string::npos) << msg;
}

TEST_F(BadScene, InvalidMjcf) {
  const std::string msg = loadErrorAfterEdit("bad_syntax.xml", good_, "<worldbody>", "<worldbody><geom");
  EXPECT_NE(msg.find("bad_syntax.xml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("invalid MJCF"), std::string::npos) << msg;
}

TEST_F(BadScene, NoGoalMarker) {
  const std::string msg = loadErrorAfterEdit("no_goal.xml", good_, R"(<text name="grtc_goal" data="obj_0"/>)", "");
  EXPECT_NE(msg.find("no_goal.xml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("no goal marker"), std::string::npos) << msg;
}

TEST_F(BadScene, GoalMarkerNamesANonObject) {
  const std::string msg = loadErrorAfterEdit("goal_wall.xml", good_, R"(data="obj_0")", R"(data="wall_back")");
  EXPECT_NE(msg.find("goal_wall.xml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'wall_back'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not a movable object"), std::string::npos) << msg;
}

TEST_F(BadScene, OverlappingObjects) {
  SceneSpec spec = easyScene();
  spec.objects[1].x = spec.objects[0].x + 0.04;  // 6 cm cylinders 4 cm apart
  spec.objects[1].y = spec.objects[0].y;
  const std::string msg = loadError(writeTemp("overlap.xml", toMjcf(spec)));
  EXPECT_NE(msg.find("overlap.xml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("overlap"), std::string::npos) << msg;
  EXPECT_NE(msg.find("obj_1"), std::string::npos) << msg;
}

TEST_F(BadScene, ObjectOutsideTheShelf) {
  SceneSpec spec = easyScene();
  spec.objects[2].x = 1.9;  // behind the back wall
  const std::string msg = loadError(writeTemp("outside.xml", toMjcf(spec)));
  EXPECT_NE(msg.find("outside.xml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'obj_2'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("outside the shelf"), std::string::npos) << msg;
}

TEST_F(BadScene, MissingRobotBody) {
  const std::string msg = loadErrorAfterEdit("no_robot.xml", good_, R"(<body name="robot")", R"(<body name="robut")");
  EXPECT_NE(msg.find("no_robot.xml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'robot'"), std::string::npos) << msg;
}

// ---- The model edit hook (loadString's ModelEdit) ----------------------------

TEST(SceneEdit, RunsOnTheCompiledModelBeforeTheChecks) {
  const std::string xml = toMjcf(easyScene());
  int calls = 0;
  const auto heavier = Scene::loadString(xml, "edited", {}, [&](mjModel* m) {
    ++calls;
    m->body_mass[mj_name2id(m, mjOBJ_BODY, "obj_1")] = 12.5;
  });
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(heavier->model()->body_mass[heavier->objects()[1].body_id], 12.5);
  // The loader checks the edited model: an object moved behind the back wall.
  try {
    Scene::loadString(xml, "moved", {}, [](mjModel* m) {
      m->qpos0[m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "obj_2_free")]] = 1.9;
    });
    ADD_FAILURE() << "the loader did not check the edited model";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'obj_2'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("outside the shelf"), std::string::npos) << e.what();
  }
}

// ---- Generator -------------------------------------------------------------

TEST(SceneGenerator, SameSeedGivesTheSameXml) {
  EXPECT_EQ(toMjcf(generateScene(42)), toMjcf(generateScene(42)));
  EXPECT_EQ(toMjcf(generateScene(42, 20)), toMjcf(generateScene(42, 20)));
}

TEST(SceneGenerator, DifferentSeedsGiveDifferentScenes) {
  EXPECT_NE(toMjcf(generateScene(1)), toMjcf(generateScene(2)));
  EXPECT_NE(toMjcf(generateScene(1)), toMjcf(generateScene(1ULL << 40 | 1)));
}

TEST(SceneGenerator, ScenesFollowTheRulesAndLoad) {
  constexpr double kInset = ShelfDims::kCylinderRadius + GeneratorRules::kWallMarginM - 1e-9;
  for (uint64_t seed = 1; seed <= 50; ++seed) {
    SCOPED_TRACE(seed);
    const SceneSpec spec = generateScene(seed, 10);
    EXPECT_FALSE(corridorBlockers(spec).empty());
    World w(Scene::loadString(toMjcf(spec), "seed"));
    const Scene& s = w.scene();
    ASSERT_EQ(s.objects().size(), 10u);
    const Pose2 goal = w.objectPose(s.goalIndex());
    EXPECT_GE(goal.x, GeneratorRules::kGoalXMin);
    EXPECT_LE(goal.x, GeneratorRules::kGoalXMax);
    EXPECT_TRUE(someObjectBlocksReach(w));
    for (size_t i = 0; i < s.objects().size(); ++i) {
      const Pose2 p = w.objectPose(int(i));
      EXPECT_TRUE(s.shelf().containsDisc(p.x, p.y, kInset)) << s.objects()[i].name;
      if (int(i) != s.goalIndex()) {
        EXPECT_GE(p.x, GeneratorRules::kOthersXMin - 1e-9);
      }
      for (size_t j = i + 1; j < s.objects().size(); ++j)
        EXPECT_GE(distance(p, w.objectPose(int(j))), GeneratorRules::kMinCentreDistM - 1e-9);
    }
  }
}

TEST(SceneGenerator, ObjectCountLimits) {
  EXPECT_THROW(generateScene(1, 0), InputError);
  EXPECT_THROW(generateScene(1, 31), InputError);
  EXPECT_EQ(generateScene(1, 1).objects.size(), 1u);
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const SceneSpec spec = generateScene(seed, 30);
    EXPECT_EQ(Scene::loadString(toMjcf(spec), "k30")->objects().size(), 30u);
  }
}

TEST(SceneGenerator, CommentsAreWellFormedXml) {
  // XML forbids "--" inside a comment; MuJoCo's parser tolerates it, others do not.
  const std::string xml = toMjcf(generateScene(3));
  for (size_t at = xml.find("<!--"); at != std::string::npos; at = xml.find("<!--", at + 4)) {
    const size_t end = xml.find("-->", at + 4);
    ASSERT_NE(end, std::string::npos);
    EXPECT_EQ(xml.substr(at + 4, end - at - 4).find("--"), std::string::npos) << xml.substr(at, end - at);
  }
}

TEST(SceneGenerator, DefaultCallIsTheBundledBenchmarksKind) {
  // generateScene(seed, K) is GeneratorOptions{K}: yaw 0, 0.065 m, 5 mm margins, outside start,
  // and the file scenes/bench/scene_01.xml (seed 1) exactly.
  GeneratorOptions bench;
  EXPECT_EQ(bench.yaw, YawMode::kZero);
  EXPECT_EQ(bench.min_spacing_m, 0.065);
  EXPECT_EQ(bench.goal_wall_margin_m, 0.005);
  EXPECT_EQ(bench.robot_start, RobotStart::kOutside);
  EXPECT_EQ(toMjcf(generateScene(1, bench)), toMjcf(generateScene(1, 10)));
  EXPECT_EQ(readText(kScenes / "bench" / "scene_01.xml"), toMjcf(generateScene(1, 10)));
  const SceneSpec spec = generateScene(7, 12);
  EXPECT_EQ(spec.comment, "generated by grtc-scene generate with seed 7 and 12 objects");
  EXPECT_EQ(spec.robot_base.x, SceneSpec{}.robot_base.x);
  EXPECT_EQ(spec.robot_base.y, SceneSpec{}.robot_base.y);
  for (const ObjectSpec& o : spec.objects) EXPECT_EQ(o.yaw, 0.0);
}

TEST(SceneGenerator, SameSeedAndOptionsGiveTheSameXml) {
  const GeneratorOptions real = GeneratorOptions::realistic();
  EXPECT_EQ(toMjcf(generateScene(42, real)), toMjcf(generateScene(42, real)));
  EXPECT_NE(toMjcf(generateScene(42, real)), toMjcf(generateScene(43, real)));
  GeneratorOptions other = real;
  other.min_spacing_m = 0.07;
  EXPECT_NE(toMjcf(generateScene(42, real)), toMjcf(generateScene(42, other)));
}

TEST(SceneGenerator, RandomYawIsSpreadOverTheCircleAndWrittenToTheFile) {
  std::vector<double> yaws;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const SceneSpec spec = generateScene(seed, GeneratorOptions::realistic());
    World w(Scene::loadString(toMjcf(spec), "yaw"));
    for (size_t i = 0; i < spec.objects.size(); ++i) {
      const double yaw = spec.objects[i].yaw;
      EXPECT_GE(yaw, -M_PI - 1e-6);
      EXPECT_LE(yaw, M_PI + 1e-6);
      EXPECT_EQ(yaw, std::round(yaw * 1e6) / 1e6);  // what the file prints, exactly
      EXPECT_NEAR(std::remainder(w.objectPose(int(i)).yaw - yaw, 2 * M_PI), 0.0, 1e-6) << spec.objects[i].name;
      yaws.push_back(yaw);
    }
  }
  ASSERT_EQ(yaws.size(), 200u);
  int quadrant[4] = {0, 0, 0, 0};
  double c = 0, s = 0;
  for (double y : yaws) {
    ++quadrant[std::clamp(int(std::floor((y + M_PI) / (M_PI / 2))), 0, 3)];
    c += std::cos(y);
    s += std::sin(y);
  }
  for (int q : quadrant) EXPECT_GE(q, 30) << "a quadrant of the circle is nearly empty";
  EXPECT_LT(std::hypot(c, s) / yaws.size(), 0.2);  // no preferred direction
  // Zero yaw with the other realistic options.
  GeneratorOptions zero = GeneratorOptions::realistic();
  zero.yaw = YawMode::kZero;
  for (const ObjectSpec& o : generateScene(5, zero).objects) EXPECT_EQ(o.yaw, 0.0);
}

TEST(SceneGenerator, MinSpacingIsRespectedAndReachedAndTouchingNeighboursLoad) {
  double closest_overall = 1e9;
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    SCOPED_TRACE(seed);
    World w(Scene::loadString(toMjcf(generateScene(seed, GeneratorOptions::realistic())), "spacing"));
    const double closest = closestPair(w);  // the positions the file holds
    EXPECT_GE(closest, 0.060);
    closest_overall = std::min(closest_overall, closest);
    EXPECT_EQ(w.checkState(), Violation::kNone);
  }
  EXPECT_LT(closest_overall, 0.0605);  // neighbours do touch (and the loader accepts them)
  GeneratorOptions wide = GeneratorOptions::realistic(6);
  wide.min_spacing_m = 0.12;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    World w(Scene::loadString(toMjcf(generateScene(seed, wide)), "wide"));
    EXPECT_GE(closestPair(w), 0.12);
  }
}

TEST(SceneGenerator, GoalsComeUpToTheWallMarginFromTheBackWall) {
  double closest_gap = 1;
  for (uint64_t seed = 1; seed <= 60; ++seed) {
    World w(Scene::loadString(toMjcf(generateScene(seed, GeneratorOptions::realistic())), "gap"));
    const double gap = goalGapToBackWall(w);
    EXPECT_GE(gap, 0.002 - 1e-9) << seed;
    EXPECT_GE(w.objectPose(w.scene().goalIndex()).x, GeneratorRules::kGoalXMin - 1e-9);
    closest_gap = std::min(closest_gap, gap);
  }
  EXPECT_LT(closest_gap, 0.004);
  // goal-x-min narrows the goal's range towards the wall.
  GeneratorOptions back = GeneratorOptions::realistic();
  back.goal_x_min_m = 1.747;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    World w(Scene::loadString(toMjcf(generateScene(seed, back)), "back"));
    const double gap = goalGapToBackWall(w);
    EXPECT_GE(gap, 0.002 - 1e-9);
    EXPECT_LE(gap, 0.010 + 1e-9);
  }
  // The bundled benchmark's options keep 5 mm.
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    World w(Scene::loadString(toMjcf(generateScene(seed, 10)), "bench"));
    EXPECT_GE(goalGapToBackWall(w), 0.005 - 1e-9);
  }
}

TEST(SceneGenerator, OriginalStartPutsTheBaseAtTheOriginClearOfEverything) {
  EXPECT_EQ(robotStartPose(RobotStart::kOriginal).x, 0.0);
  EXPECT_EQ(robotStartPose(RobotStart::kOutside).x, SceneSpec{}.robot_base.x);
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE(seed);
    const SceneSpec spec = generateScene(seed, GeneratorOptions::realistic());
    EXPECT_FALSE(corridorBlockers(spec).empty());
    World w(Scene::loadString(toMjcf(spec), "original"));  // the loader: robot clear of the shelf
    const Pose2 base = w.robotPose(), grip = w.gripperPose();
    EXPECT_NEAR(base.x, 0.0, 1e-12);
    EXPECT_NEAR(base.y, 0.0, 1e-12);
    EXPECT_NEAR(base.yaw, 0.0, 1e-12);
    EXPECT_NEAR(grip.x, 1.268, 1e-9);
    EXPECT_NEAR(grip.y, -0.1785, 1e-9);
    EXPECT_GT(grip.x + 0.059, ShelfDims::kInteriorXMin);  // fingertips past the opening
    const std::vector<std::string> contacts = robotObjectContacts(w);
    EXPECT_TRUE(contacts.empty()) << contacts.front();
    EXPECT_EQ(w.checkState(), Violation::kNone);
    EXPECT_TRUE(someObjectBlocksReach(w));  // the corridor starts at the start gripper point
  }
  // The contact check sees an object on a finger (the loader does not reject that).
  SceneSpec on_finger = generateScene(1, GeneratorOptions::realistic(1));
  on_finger.objects[0].x = 1.30;
  on_finger.objects[0].y = -0.10;
  World touched(Scene::loadString(toMjcf(on_finger), "on_finger"));
  EXPECT_FALSE(robotObjectContacts(touched).empty());
  GeneratorOptions outside = GeneratorOptions::realistic();
  outside.robot_start = RobotStart::kOutside;
  World w(Scene::loadString(toMjcf(generateScene(3, outside)), "outside"));
  EXPECT_NEAR(w.robotPose().x, SceneSpec{}.robot_base.x, 1e-12);
}

TEST(SceneGenerator, BadOptionsAreInputErrorsNamingTheOption) {
  auto with = [](auto change) {
    GeneratorOptions o = GeneratorOptions::realistic();
    change(o);
    return generatorError(o);
  };
  EXPECT_EQ(generatorError(GeneratorOptions::realistic()), "");
  EXPECT_NE(with([](GeneratorOptions& o) { o.num_objects = 0; }).find("objects 0"), std::string::npos);
  EXPECT_NE(with([](GeneratorOptions& o) { o.min_spacing_m = 0.059; }).find("min-spacing 0.059"), std::string::npos);
  EXPECT_NE(with([](GeneratorOptions& o) { o.min_spacing_m = 0.3; }).find("min-spacing 0.3"), std::string::npos);
  EXPECT_NE(with([](GeneratorOptions& o) { o.min_spacing_m = std::nan(""); }).find("min-spacing"), std::string::npos);
  EXPECT_NE(with([](GeneratorOptions& o) { o.goal_wall_margin_m = -0.001; }).find("goal-wall-margin -0.001"),
            std::string::npos);
  EXPECT_NE(with([](GeneratorOptions& o) { o.goal_wall_margin_m = 0.2; }).find("goal-wall-margin 0.2"),
            std::string::npos);
  EXPECT_NE(with([](GeneratorOptions& o) { o.goal_x_min_m = 1.2; }).find("goal-x-min 1.2"), std::string::npos);
  // 1.756 is beyond the back wall limit 1.755 for a 2 mm margin.
  EXPECT_NE(with([](GeneratorOptions& o) { o.goal_x_min_m = 1.756; }).find("goal-x-min 1.756"), std::string::npos);
  EXPECT_NE(with([](GeneratorOptions& o) { o.yaw = static_cast<YawMode>(7); }).find("yaw"), std::string::npos);
  EXPECT_NE(with([](GeneratorOptions& o) { o.robot_start = static_cast<RobotStart>(7); }).find("robot-start"),
            std::string::npos);
}

TEST(SceneGenerator, CommentRecordsTheOptions) {
  const std::string xml = toMjcf(generateScene(101, GeneratorOptions::realistic()));
  EXPECT_NE(xml.find("<!-- generated by grtc-scene generate with seed 101 and 10 objects with the options objects 10, "
                     "yaw random, min-spacing 0.06, goal-wall-margin 0.002, goal-x-min 1.66, robot-start original"),
            std::string::npos)
      << xml.substr(0, 400);
  for (size_t at = xml.find("<!--"); at != std::string::npos; at = xml.find("<!--", at + 4)) {
    const size_t end = xml.find("-->", at + 4);
    ASSERT_NE(end, std::string::npos);
    EXPECT_EQ(xml.substr(at + 4, end - at - 4).find("--"), std::string::npos) << xml.substr(at, end - at);
  }
}

TEST(SceneGenerator, CorridorCoversTheFingerSpanUpToTheGoal) {
  const ReachCorridor c(0.0, 0.0, 1.0, 0.0);
  const double r = 0.03, edge = kFingerOuterHalfSpanM + r;
  EXPECT_TRUE(c.blocks(0.5, 0.0, r));
  EXPECT_TRUE(c.blocks(0.5, edge - 1e-3, r));
  EXPECT_FALSE(c.blocks(0.5, edge + 1e-3, r));
  EXPECT_TRUE(c.blocks(0.99, -0.07, r));   // beside the goal, reached first
  EXPECT_FALSE(c.blocks(1.07, 0.0, r));    // behind the goal
}

// ---- Pictures and plan overlays --------------------------------------------

class SceneRender : public testing::Test {
 protected:
  World world_{Scene::loadFile((kScenes / "bench" / "scene_01.xml").string())};
};

TEST_F(SceneRender, WritesPngAndSvg) {
  const fs::path png = fs::path(testing::TempDir()) / "scene_01.png";
  const fs::path svg = fs::path(testing::TempDir()) / "scene_01.svg";
  renderScene(world_, png.string());
  RenderOptions svg_options;
  svg_options.title = "scene 01";
  svg_options.view = RenderView::shelf();
  renderScene(world_, svg.string(), svg_options);
  ASSERT_GT(fs::file_size(png), 1000u);
  EXPECT_EQ(readText(png).substr(1, 3), "PNG");
  ASSERT_GT(fs::file_size(svg), 1000u);
  EXPECT_NE(readText(svg).find("<svg"), std::string::npos);
}

TEST_F(SceneRender, UnknownExtensionIsAnInputError) {
  const std::string out = (fs::path(testing::TempDir()) / "scene.jpg").string();
  try {
    renderScene(world_, out);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(".jpg"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(SceneRender, ReadsAndDrawsAPlan) {
  std::string objects;
  for (int i = 0; i < 10; ++i)
    objects += fmt::format("{}\"obj_{}\":{{\"x\":1.5,\"y\":0,\"yaw\":0}}", i ? "," : "", i);
  const std::string state = R"({"t":0,"robot":{"x":-0.22,"y":0.13,"yaw":0},"objects":{)" + objects + "}}";
  const fs::path plan = writeTemp("plan.json", R"({"format":"grtc-plan","version":1,"controls":[],"states":[)" +
                                                    state + "," + state + "]}");
  const auto path = readPlanPath(plan.string(), world_.scene());
  ASSERT_EQ(path.size(), 2u);
  EXPECT_DOUBLE_EQ(path[1].robot.x, -0.22);
  const fs::path png = fs::path(testing::TempDir()) / "plan.png";
  RenderOptions plan_options;
  plan_options.path = path;
  renderScene(world_, png.string(), plan_options);
  EXPECT_GT(fs::file_size(png), 1000u);
}

TEST_F(SceneRender, MalformedPlansNameTheFileAndField) {
  const auto errorFor = [&](const std::string& name, const std::string& json) -> std::string {
    try {
      readPlanPath(writeTemp(name, json).string(), world_.scene());
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  std::string msg = errorFor("p1.json", R"({"format":"grtc-plan","version":1})");
  EXPECT_NE(msg.find("p1.json"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'states'"), std::string::npos) << msg;
  msg = errorFor("p2.json", R"({"format":"other","version":1,"states":[]})");
  EXPECT_NE(msg.find("'format'"), std::string::npos) << msg;
  msg = errorFor("p3.json", R"({"format":"grtc-plan","version":1,"states":[{"robot":{"x":0,"y":0},"objects":{}}]})");
  EXPECT_NE(msg.find("states[0].robot.yaw"), std::string::npos) << msg;
  msg = errorFor("p4.json", R"({"format":"grtc-plan","version":1,"states":[{"robot":{"x":0,"y":0,"yaw":0},"objects":{"ghost":{}}}]})");
  EXPECT_NE(msg.find("states[0].objects.ghost"), std::string::npos) << msg;
  msg = errorFor("p5.json", "{not json");
  EXPECT_NE(msg.find("p5.json"), std::string::npos) << msg;
  msg = errorFor("p6.json", R"({"format":"grtc-plan","version":1,"states":[{"robot":{"x":0,"y":0,"yaw":0},"objects":{}}]})");
  EXPECT_NE(msg.find("states[0].objects.obj_0"), std::string::npos) << msg;
  try {
    readPlanPath("/nonexistent/plan.json", world_.scene());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/plan.json"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace grtc::sim
