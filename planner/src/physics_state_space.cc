#include "grtc/planner/physics_state_space.h"

#include <ompl/base/ProjectionEvaluator.h>

#include <cstring>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "grtc/sim/grasp.h"

namespace grtc::planner {
namespace {

/// Leaves the snapshot component untouched: sampled states are only targets.
class NoSnapshotSampler : public ob::StateSampler {
 public:
  using ob::StateSampler::StateSampler;
  void sampleUniform(ob::State*) override {}
  void sampleUniformNear(ob::State*, const ob::State*, double) override {}
  void sampleGaussian(ob::State*, const ob::State*, double) override {}
};

/// KPIECE1 projection on the robot base pose (x, y, yaw), as the paper used.
class BasePoseProjection : public ob::ProjectionEvaluator {
 public:
  BasePoseProjection(const ob::StateSpace* space, double cell)
      : ob::ProjectionEvaluator(space), cell_(cell) {}
  unsigned int getDimension() const override { return 3; }
  void defaultCellSizes() override { cellSizes_ = {cell_, cell_, cell_}; }
  void project(const ob::State* s, Eigen::Ref<Eigen::VectorXd> out) const override {
    const Pose2 p = PhysicsStateSpace::robotPose(s);
    out[0] = p.x;
    out[1] = p.y;
    out[2] = p.yaw;
  }

 private:
  double cell_;
};

}  // namespace

SnapshotSpace::SnapshotSpace(int size) : size_(size) {
  setName("PhysicsSnapshot" + getName());
}

void SnapshotSpace::copyState(ob::State* destination, const ob::State* source) const {
  auto* d = destination->as<StateType>();
  const auto* s = source->as<StateType>();
  std::memcpy(d->values, s->values, sizeof(mjtNum) * size_);
  d->violation = s->violation;
  d->steps = s->steps;
}

bool SnapshotSpace::equalStates(const ob::State* a, const ob::State* b) const {
  const auto* x = a->as<StateType>();
  const auto* y = b->as<StateType>();
  return x->violation == y->violation && x->steps == y->steps &&
         std::memcmp(x->values, y->values, sizeof(mjtNum) * size_) == 0;
}

void SnapshotSpace::interpolate(const ob::State* from, const ob::State* to, double t,
                                ob::State* state) const {
  copyState(state, t < 0.5 ? from : to);
}

ob::StateSamplerPtr SnapshotSpace::allocDefaultStateSampler() const {
  return std::make_shared<NoSnapshotSampler>(this);
}

ob::State* SnapshotSpace::allocState() const {
  auto* s = new StateType();
  s->values = new mjtNum[size_]();
  return s;
}

void SnapshotSpace::freeState(ob::State* state) const {
  auto* s = state->as<StateType>();
  delete[] s->values;
  delete s;
}

unsigned int SnapshotSpace::getSerializationLength() const {
  return sizeof(mjtNum) * size_ + 2 * sizeof(int);
}

void SnapshotSpace::serialize(void* serialization, const ob::State* state) const {
  const auto* s = state->as<StateType>();
  std::memcpy(serialization, s->values, sizeof(mjtNum) * size_);
  char* tail = static_cast<char*>(serialization) + sizeof(mjtNum) * size_;
  std::memcpy(tail, &s->violation, sizeof(int));
  std::memcpy(tail + sizeof(int), &s->steps, sizeof(int));
}

void SnapshotSpace::deserialize(ob::State* state, const void* serialization) const {
  auto* s = state->as<StateType>();
  std::memcpy(s->values, serialization, sizeof(mjtNum) * size_);
  const char* tail = static_cast<const char*>(serialization) + sizeof(mjtNum) * size_;
  std::memcpy(&s->violation, tail, sizeof(int));
  std::memcpy(&s->steps, tail + sizeof(int), sizeof(int));
}

PhysicsStateSpace::PhysicsStateSpace(std::shared_ptr<const sim::Scene> scene,
                                     const StateSpaceConfig& config)
    : scene_(std::move(scene)), config_(config) {
  setName("RTC" + getName());
  const sim::ShelfInterior& shelf = scene_->shelf();
  const int n = static_cast<int>(scene_->objects().size());

  // Base bounds: every base pose that puts the gripper between a little in
  // front of the shelf and its back wall, for gripper yaws within
  // +-max_yaw_rad (OMPL rejects a start state outside them), plus a margin.
  auto robot = std::make_shared<ob::SE2StateSpace>();
  const Pose2& g = scene_->gripperInBase();
  const double m = config.robot_margin_m;
  double lo[2] = {1e9, 1e9}, hi[2] = {-1e9, -1e9};
  for (double gx : {shelf.x_min - 0.3, shelf.x_max})
    for (double gy : {shelf.y_min, shelf.y_max})
      for (double yaw : {-config.max_yaw_rad, 0.0, config.max_yaw_rad}) {
        const double c = std::cos(yaw), s = std::sin(yaw);
        const double bx = gx - (c * g.x - s * g.y), by = gy - (s * g.x + c * g.y);
        lo[0] = std::min(lo[0], bx), hi[0] = std::max(hi[0], bx);
        lo[1] = std::min(lo[1], by), hi[1] = std::max(hi[1], by);
      }
  for (const Pose2& p : config.must_contain) {
    lo[0] = std::min(lo[0], p.x), hi[0] = std::max(hi[0], p.x);
    lo[1] = std::min(lo[1], p.y), hi[1] = std::max(hi[1], p.y);
  }
  ob::RealVectorBounds rb(2);
  for (int k = 0; k < 2; ++k) rb.setLow(k, lo[k] - m), rb.setHigh(k, hi[k] + m);
  robot->setBounds(rb);

  auto positions = std::make_shared<ob::RealVectorStateSpace>(2 * n);
  ob::RealVectorBounds pb(2 * n);
  // Object centres stay inside the shelf (validity allows a few mm of
  // contact penetration against walls, hence the slack).
  const double slack = 0.01;
  for (int i = 0; i < n; ++i) {
    pb.setLow(2 * i, shelf.x_min - slack), pb.setHigh(2 * i, shelf.x_max + slack);
    pb.setLow(2 * i + 1, shelf.y_min - slack), pb.setHigh(2 * i + 1, shelf.y_max + slack);
  }
  positions->setBounds(pb);
  auto yaws = std::make_shared<ob::RealVectorStateSpace>(n);
  yaws->setBounds(-std::numbers::pi, std::numbers::pi);

  addSubspace(robot, 1.0);
  addSubspace(positions, config.object_distance_weight);
  addSubspace(yaws, 0.0);
  addSubspace(std::make_shared<SnapshotSpace>(scene_->snapshotSize()), 0.0);
  lock();
}

const ob::SE2StateSpace::StateType* PhysicsStateSpace::robot(const ob::State* s) {
  return s->as<ob::CompoundState>()->as<ob::SE2StateSpace::StateType>(0);
}
ob::SE2StateSpace::StateType* PhysicsStateSpace::robot(ob::State* s) {
  return s->as<ob::CompoundState>()->as<ob::SE2StateSpace::StateType>(0);
}
Pose2 PhysicsStateSpace::robotPose(const ob::State* s) {
  const auto* r = robot(s);
  return {r->getX(), r->getY(), r->getYaw()};
}
const double* PhysicsStateSpace::objectPositions(const ob::State* s) {
  return s->as<ob::CompoundState>()->as<ob::RealVectorStateSpace::StateType>(1)->values;
}
const SnapshotSpace::StateType* PhysicsStateSpace::snapshot(const ob::State* s) {
  return s->as<ob::CompoundState>()->as<SnapshotSpace::StateType>(3);
}
SnapshotSpace::StateType* PhysicsStateSpace::snapshot(ob::State* s) {
  return s->as<ob::CompoundState>()->as<SnapshotSpace::StateType>(3);
}

void PhysicsStateSpace::readFromWorld(const sim::World& world, ob::State* s, sim::Violation v,
                                      int steps) const {
  const Pose2 r = world.robotPose();
  auto* rs = robot(s);
  rs->setXY(r.x, r.y);
  rs->setYaw(wrapAngle(r.yaw));
  auto* cs = s->as<ob::CompoundState>();
  double* pos = cs->as<ob::RealVectorStateSpace::StateType>(1)->values;
  double* yaw = cs->as<ob::RealVectorStateSpace::StateType>(2)->values;
  const int n = static_cast<int>(scene_->objects().size());
  for (int i = 0; i < n; ++i) {
    const Pose2 p = world.objectPose(i);
    pos[2 * i] = p.x;
    pos[2 * i + 1] = p.y;
    yaw[i] = p.yaw;
  }
  auto* snap = snapshot(s);
  world.saveSnapshot(snap->values);
  snap->violation = static_cast<int>(v);
  snap->steps = steps;
}

void PhysicsStateSpace::writeToWorld(const ob::State* s, sim::World& world) const {
  world.restoreSnapshot(snapshot(s)->values);
}

void PhysicsStateSpace::registerProjections() {
  registerDefaultProjection(std::make_shared<BasePoseProjection>(this, config_.projection_cell_m));
}

}  // namespace grtc::planner
