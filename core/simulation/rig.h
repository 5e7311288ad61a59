#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry/camera.h"
#include "core/io/marker_trajectories.h"
#include "core/io/markerset.h"
#include "core/util/option_registry.h"

namespace skeltrack {

// The space a motion occupies, in world mm, with the world's vertical axis.
struct MotionVolume {
  Eigen::Vector3d min_mm = Eigen::Vector3d::Zero();  // robust (1st percentile) bounds
  Eigen::Vector3d max_mm = Eigen::Vector3d::Zero();  // robust (99th percentile) bounds
  Eigen::Vector3d up_in_world = Eigen::Vector3d::UnitZ();  // unit, +-X, +-Y or +-Z

  Eigen::Vector3d Center() const { return 0.5 * (min_mm + max_mm); }
  // Half the diagonal of the box, mm.
  double Radius() const { return 0.5 * (max_mm - min_mm).norm(); }
};

// Detects the vertical axis of a trial. C3D files are usually Z-up and TRC
// files (OpenSim, MOTEK) often Y-up, but neither format says so reliably, so
// it is measured: the vertical axis is the one along which the markers of a
// single frame spread most (a person is taller than wide), as the median over
// frames of each axis' per-frame extent; this holds for standing, walking and
// most sport motions (not for a trial spent lying on the floor). Its sign
// points from markers the marker set attaches to the ankles towards markers
// attached to the neck/shoulders when the marker set names such joints, and
// otherwise towards the side where most data lie (floor at zero).
Eigen::Vector3d DetectUpAxis(const MarkerTrajectories& trajectories,
                             const MarkerSet* marker_set = nullptr);

// Robust bounds of the valid positions of a trial and its up axis.
MotionVolume ComputeMotionVolume(const MarkerTrajectories& trajectories,
                                 const Eigen::Vector3d& up_in_world);

// How an N-camera rig is laid out around a motion.
struct RigOptions {
  int num_cameras = 8;   // number of cameras, 2..32
  int width_px = 1280;   // sensor width, px
  int height_px = 1024;  // sensor height, px
  // Cameras stand on a ring around the volume centre, this far beyond the
  // volume's radius (mm); the focal length is then chosen to frame the volume.
  double standoff_mm = 1800.0;
  double min_distance_mm = 2500.0;  // smallest horizontal distance to the centre, mm
  // The volume's bounding sphere fills this fraction of the smaller image side.
  double fill_fraction = 0.85;
  // Camera heights above the floor (the volume's lowest point), cycled over the
  // cameras as low / middle / high rows, mm.
  double low_height_mm = 700.0;
  double middle_height_mm = 1700.0;
  double high_height_mm = 2700.0;
  double azimuth_jitter_deg = 8.0;  // random deviation from even spacing, deg
  double aim_jitter_mm = 80.0;      // random offset of the aim point, mm
  // Radial distortion k1 drawn uniformly in [-max, -max/3]; mild barrel.
  double max_k1 = 0.08;
  double max_principal_offset_px = 8.0;  // principal point off the image centre, px
  int seed = 1;                          // makes the rig reproducible

  // Registry of the numeric fields (CLI, config files, option panels).
  static const OptionRegistry<RigOptions>& Registry();
  // "" when valid, else a readable message naming the first bad field.
  std::string Check() const;
};

// Places `options.num_cameras` cameras around `volume` at several heights,
// all aimed at its centre, with realistic intrinsics (focal length framing the
// volume) and mild lens distortion. Cameras are named cam_0 .. cam_{N-1}.
// Deterministic for a given seed. Throws std::invalid_argument when
// options.Check() fails.
std::vector<Camera> GenerateRig(const MotionVolume& volume, const RigOptions& options);

// A look-at camera pose: the camera at `center_in_world` looking at `target`,
// image y down along -up. Returns the world -> camera rotation (OpenCV axes).
Eigen::Matrix3d LookAtRotation(const Eigen::Vector3d& center_in_world,
                               const Eigen::Vector3d& target_in_world,
                               const Eigen::Vector3d& up_in_world);

}  // namespace skeltrack
