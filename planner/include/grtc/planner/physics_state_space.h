// The RTC planning state: robot SE(2), every object's planar pose, and the full
// physics snapshot the state was reached with.
//
// The snapshot lives in a zero-weight component, so distances, sampling and
// KPIECE projections see only the poses, while propagation restarts from the
// exact physics state (facts.md: the original reset object z, roll, pitch and
// solver state at every propagation).
#pragma once

#include <mujoco/mujoco.h>
#include <ompl/base/StateSpace.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>

#include <memory>
#include <vector>

#include "grtc/sim/world.h"

namespace grtc::planner {

namespace ob = ompl::base;

/// A component holding one physics snapshot and the validity of the motion
/// that produced it. It contributes nothing to distances and is never sampled.
class SnapshotSpace : public ob::StateSpace {
 public:
  class StateType : public ob::State {
   public:
    mjtNum* values = nullptr;
    int violation = 0;  ///< sim::Violation of the motion that ended here
    int steps = 0;      ///< physics steps of that motion (fewer when it stopped at the goal)
  };

  explicit SnapshotSpace(int size);

  unsigned int getDimension() const override { return 0; }
  // Positive only because OMPL requires it; the component has weight 0.
  double getMaximumExtent() const override { return 1.0; }
  double getMeasure() const override { return 1.0; }
  void enforceBounds(ob::State*) const override {}
  bool satisfiesBounds(const ob::State*) const override { return true; }
  void copyState(ob::State* destination, const ob::State* source) const override;
  double distance(const ob::State*, const ob::State*) const override { return 0.0; }
  bool equalStates(const ob::State* a, const ob::State* b) const override;
  /// Snapshots cannot be blended: the result takes the nearer end's snapshot.
  void interpolate(const ob::State* from, const ob::State* to, double t,
                   ob::State* state) const override;
  ob::StateSamplerPtr allocDefaultStateSampler() const override;
  ob::State* allocState() const override;
  void freeState(ob::State* state) const override;
  unsigned int getSerializationLength() const override;
  void serialize(void* serialization, const ob::State* state) const override;
  void deserialize(ob::State* state, const void* serialization) const override;

  int size() const { return size_; }

 private:
  int size_;
};

struct StateSpaceConfig {
  double object_distance_weight = 0.25;  ///< relative to the robot SE(2) weight of 1
  double robot_margin_m = 0.1;           ///< base bounds beyond what reaching the shelf needs
  double max_yaw_rad = 0.6;              ///< gripper yaws the base bounds allow for
  /// Base poses the bounds must contain (the start: OMPL rejects a start
  /// state outside them, and a push can leave the base anywhere).
  std::vector<Pose2> must_contain;
  double projection_cell_m = 0.05;       ///< KPIECE grid cell on the base (x, y, yaw); paper 0.05
};

/// Compound space: [0] robot SE(2), [1] object positions (x0, y0, x1, y1, ...),
/// [2] object yaws (weight 0), [3] snapshot (weight 0).
class PhysicsStateSpace : public ob::CompoundStateSpace {
 public:
  PhysicsStateSpace(std::shared_ptr<const sim::Scene> scene, const StateSpaceConfig& config = {});

  const sim::Scene& scene() const { return *scene_; }

  // Component access.
  static const ob::SE2StateSpace::StateType* robot(const ob::State* s);
  static ob::SE2StateSpace::StateType* robot(ob::State* s);
  static Pose2 robotPose(const ob::State* s);
  static const double* objectPositions(const ob::State* s);
  static const SnapshotSpace::StateType* snapshot(const ob::State* s);
  static SnapshotSpace::StateType* snapshot(ob::State* s);

  /// Fills every component from the world's current physics state.
  void readFromWorld(const sim::World& world, ob::State* s, sim::Violation v, int steps = 0) const;
  /// Puts the world into the state's physics snapshot.
  void writeToWorld(const ob::State* s, sim::World& world) const;

  /// Gripper (x, y) and yaw: the default projection for KPIECE.
  void registerProjections() override;

 private:
  std::shared_ptr<const sim::Scene> scene_;
  StateSpaceConfig config_;
};

}  // namespace grtc::planner
