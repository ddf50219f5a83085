// The world as rviz draws it (the sim node's world/markers): the renderer's merged face rectangles
// as one TRIANGLE_LIST, or every surface voxel as a CUBE_LIST, kept within a byte budget.
#pragma once

#include <cstddef>
#include <string>

#include <visualization_msgs/Marker.h>

#include "sim/simulator.h"

namespace uav_dqn::sim {

// The world's marker (frame and stamp left to the caller): faces (true) or voxels, leaving out
// what lies above max_z_m (the ceiling, so that rviz sees inside). A marker that would serialise to
// more than budget_bytes (a large or rough scan: 143k occupied leaves of a laser-scanned building
// made 48 MB of faces) is drawn instead as cubes of the coarsest power-of-two multiple of the
// resolution that fits, each in the mean colour of the surface voxels inside it, and `note` says
// so (empty otherwise).
visualization_msgs::Marker worldMarker(const Simulator& sim, bool faces, double max_z_m, size_t budget_bytes,
                                       std::string* note);

// Bytes of a marker's points and colours on the wire (about what rviz is latched).
size_t markerBytes(const visualization_msgs::Marker& m);

}  // namespace uav_dqn::sim
