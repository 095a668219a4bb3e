// Our plane-cylinder contact function, installed in MuJoCo's collision table.
//
// Why (measured, BENCHMARKS.md "Yaw invariance"): MuJoCo 2.2.2's own function
// finds the lowest rim point of the cylinder's bottom cap from the component
// of the plane normal perpendicular to the cylinder axis. For a cylinder at
// rest that component is rounding noise (about 1e-15), yet above MuJoCo's
// 1e-15 cut-off it is normalised and taken as a direction; noise along the
// axis then points the "lowest" rim point upwards, the function reports no
// contact, and the resting cylinder falls through the table for several steps
// and rocks back past the tip limit. A cylinder with yaw 0 never has that
// noise (its quaternion is exact), which is why only yawed cylinders did it.
//
// Here the direction is trusted only when the tilt exceeds kUprightTiltRad;
// below it the cylinder is treated as upright and the contact triangle is laid
// out along the plane's x axis, so an upright cylinder gets the same contacts
// at every yaw. Otherwise the contacts are MuJoCo's: the lowest rim point of
// the cap nearer the plane, the other cap's lowest point, and two more rim
// points of the near cap at +-120 degrees, each when within the margin.
#pragma once

#include <mujoco/mujoco.h>

namespace grtc::sim {

/// Tilts below this are treated as upright: 6 orders of magnitude above the
/// rounding noise, and the depth it ignores (radius x tilt) is 3e-11 m.
inline constexpr double kUprightTiltRad = 1e-9;

/// Same signature and contact conventions as MuJoCo's collision functions
/// (geom g1 is the plane, g2 the cylinder; normal from plane to cylinder).
int planeCylinderContacts(const mjModel* m, const mjData* d, mjContact* con, int g1, int g2,
                          mjtNum margin);

/// Puts planeCylinderContacts in mjCOLLISIONFUNC (process-wide, idempotent,
/// thread-safe) unless MuJoCo's own was chosen. Scene loading calls it, so
/// every world simulates with it.
void installPlaneCylinderContacts();

/// Which plane-cylinder function the process uses from now on. Only for
/// measurements that compare the two in one run (`grtc-bench physics
/// --plane-cylinder mujoco`); call it before any scene is loaded.
enum class PlaneCylinderFunction { kGrtc, kMujoco };
void usePlaneCylinderFunction(PlaneCylinderFunction which);
PlaneCylinderFunction planeCylinderFunction();

}  // namespace grtc::sim
