#pragma once

#include <Eigen/Core>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/calibration/centre_of_rotation.h"
#include "core/calibration/rigid_clusters.h"
#include "core/io/marker_trajectories.h"
#include "core/io/markerset.h"
#include "core/skeleton/skeleton.h"

namespace skeltrack {

// How a joint centre was obtained.
enum class JointCentreMethod {
  kSphereFit,       // functional: child markers' sphere centre in the parent set's frame
  kMarkerMidpoint,  // fallback: midpoint of the markers at the joint
  kHipMidpoint,     // the pelvis: midpoint of the two hip centres
  kMissing,         // not enough data
};
std::string ToString(JointCentreMethod method);

// Options of the joint-centre step (Herda et al. 3.2).
struct JointCentreOptions {
  RigidClusterOptions rigid;    // which markers move together
  CentreOfRotationOptions cor;  // the sphere fits
  // A functional estimate whose coverage (range of motion) is below this is
  // replaced by the fallback, degrees, [0, 180].
  double min_coverage_deg = 20.0;
  // ... for a joint bracketed by two or more markers of the parent's segment
  // (a wrist bar: WRA and WRB on the forearm), whose midpoint is a good
  // centre on its own: a functional estimate over a narrow range is worse
  // (the OptiTrack tennis serve's left wrist, 40 deg: forearm 214 mm against
  // 257 on the right, tracked 87.8 -> 90.6 %), degrees, [0, 180].
  double min_coverage_bracketed_deg = 60.0;
  // ... or whose RMS sphere residual exceeds this, mm, (0, 1000].
  double max_residual_mm = 25.0;
  // A marker of a child's child segment joins the child set when its own
  // sphere residual about the centre is below max(this, 2 x the set's), mm, (0, 1000].
  double extension_residual_mm = 3.0;
  // When the parent set has fewer than 3 rigid markers, the rigid range is
  // multiplied by 1.5 up to this many times (noted in the estimate), [0, 10].
  int max_relax_steps = 3;
  // Pairwise-distance statistics use every n-th frame, [1, 1000].
  int distance_frame_stride = 2;
  // A marker of a child's child segment joins the child set only when this
  // quantile of its distance deviation from the centre stays within the
  // tolerance: a grandchild joint that moves in one short phase of the
  // calibration motion (the wrist, 2 s of 35) must not hide in an RMS, (0, 1].
  double extension_quantile = 0.99;
  // The joints estimated, in this order (parents before children). Default:
  // the paper's 13 key joints, plus the lumbar and neck joints of the
  // default skeleton's spine (the torso is one rigid segment between them,
  // so their centres are functional centres of the torso about the pelvis
  // and of the head about the torso, as Herda et al. 3.2 do for the limbs).
  std::vector<std::string> joints = {"l_hip",   "r_hip",      "pelvis",     "lumbar",
                                     "neck",    "l_knee",     "r_knee",     "l_ankle",
                                     "r_ankle", "l_shoulder", "r_shoulder", "l_elbow",
                                     "r_elbow", "l_wrist",    "r_wrist"};
  // Joints whose markers do not surround them (the lumbar joint's T10, STRN
  // and RBAC sit 100-250 mm above it): no marker-midpoint fallback; a failed
  // functional estimate leaves them to the anthropometric table.
  std::vector<std::string> no_midpoint_fallback = {"lumbar", "neck"};
  // The default skeleton's torso is one rigid segment from the lumbar joint
  // to the neck; a real spine bends along its length, and a functional
  // centre of a non-rigid torso lands far from any joint. The spine joints'
  // functional centres are used only when their sphere residual is below
  // this, mm, (0, 1000]; otherwise (as for CMU and HDM05 subjects, 5-9 mm)
  // they are left to the anthropometric table.
  std::vector<std::string> spine_joints = {"lumbar", "neck"};
  double spine_max_residual_mm = 2.5;
  // Returns "" when valid, else a readable message.
  std::string Check() const;
};

// One estimated joint centre over the motion, with its quality.
struct JointCentreEstimate {
  std::string joint;
  JointCentreMethod method = JointCentreMethod::kMissing;
  std::string note;  // why a fallback was used, or "" for the functional method
  std::vector<std::string> parent_markers;  // labels ("l_hip@centre" for a centre)
  std::vector<std::string> child_markers;
  double parent_rigidity_mm = 0.0;  // RMS std of the parent set's distances
  double residual_mm = 0.0;         // RMS sphere residual (functional only)
  double coverage_deg = 0.0;        // range of motion (functional only)
  bool weak_direction = false;      // a hinge: the axis component from the prior
  double conditioning = 0.0;        // smallest / largest information of the sphere fit
  int frames_used = 0;
  int frames_valid = 0;  // frames with a position
  std::vector<std::optional<Eigen::Vector3d>> position_in_world;  // per frame, mm
};

// Estimates the key joints' centres (Herda et al. 3.2): for each joint J with
// parent P in `skeleton`, the parent set is the largest rigid cluster of the
// markers on P's segment and of the markers on J's segment (and P's other
// children's) whose marker set names no segment (with P's centre once known,
// as a virtual marker): a marker the marker set puts on J's segment never
// joins the parent set, even when J moves in only a short phase of the
// motion; the child set is the rigid cluster of J's remaining markers plus the
// markers of J's children that stay on J's sphere; J's centre is their sphere centre in
// the parent frame (FitSphereCentre), hinge axes resolved toward P's centre.
// Fallbacks (documented per joint in `note`): the midpoint of J's markers
// that are rigid with the parent set (wrists, ankles), the hip midpoint
// (pelvis). Markers map to joints through the marker set (segment first).
// `progress` (may be empty) is called before each joint with the joints done
// and the total; when it returns false the estimates so far are returned.
// `per_joint` gives some joints their own options (a reviewer's re-run with
// other thresholds: the studio's calibration inspection); the order, the
// joints estimated and the distance statistics stay those of `options`, and
// the joints after one see its new centre.
using JointCentreProgress = std::function<bool(int done, int total)>;
using JointCentreOverrides = std::map<std::string, JointCentreOptions>;
std::vector<JointCentreEstimate> EstimateJointCentres(
    const MarkerTrajectories& trajectories, const MarkerSet& marker_set,
    const SkeletonDefinition& skeleton, const JointCentreOptions& options,
    const JointCentreProgress& progress = {}, const JointCentreOverrides& per_joint = {});

// For every trajectory marker, the skeleton joint whose segment it rides on
// (marker set `segment` first, then `joint`), or -1 when the label is not in
// the marker set or names an unknown joint.
std::vector<int> MarkerJoints(const MarkerTrajectories& trajectories,
                              const MarkerSet& marker_set,
                              const SkeletonDefinition& skeleton);

}  // namespace skeltrack
