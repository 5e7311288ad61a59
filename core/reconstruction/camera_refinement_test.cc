#include "core/reconstruction/camera_refinement.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/reconstruction/synthetic_scene.h"

namespace skeltrack {
namespace {

// A camera turned about its own x axis by `degrees`, then moved by
// `shift_mm` (world).
Camera Bumped(const Camera& camera, double degrees, const Eigen::Vector3d& shift_mm) {
  return TurnedAndMoved(
      camera,
      Eigen::AngleAxisd(degrees * M_PI / 180.0, Eigen::Vector3d::UnitX())
          .toRotationMatrix(),
      shift_mm);
}

// Median distance (px) between where two versions of a camera put the points.
double MedianDisagreement(const Camera& a, const Camera& b,
                          const std::vector<std::vector<Eigen::Vector3d>>& points) {
  std::vector<double> d;
  for (const auto& frame : points) {
    for (const Eigen::Vector3d& x : frame) {
      const auto pa = a.Project(x), pb = b.Project(x);
      if (pa && pb) d.push_back((*pa - *pb).norm());
    }
  }
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

struct Rig {
  std::vector<std::vector<Eigen::Vector3d>> truth;
  std::vector<Camera> cameras;  // as the images were made
  RenderedScene rendered;
};

Rig MakeRig(int cameras) {
  Rig rig;
  rig.truth = MakeSmoothMotion(30, 200, 100.0, 5);
  rig.cameras = MakeCameraRing(cameras);
  RenderOptions render;
  render.noise_px = 0.25;
  render.random_ghosts_per_camera = 1;
  rig.rendered = RenderCentroids(rig.cameras, rig.truth, 100.0, render);
  return rig;
}

TEST(CameraRefinementTest, AWellCalibratedRigIsLeftAlone) {
  const Rig rig = MakeRig(6);
  const CameraRefinement r =
      RefineCameraPoses(rig.cameras, rig.rendered.capture.frames, {}, {});
  EXPECT_TRUE(r.looked);
  EXPECT_FALSE(r.applied);
  EXPECT_TRUE(r.cameras.empty());
  ASSERT_EQ(r.before_px.size(), 6u);
  for (double px : r.before_px) EXPECT_LT(px, 0.6);
  EXPECT_TRUE(CameraRefinementNotes(r, rig.cameras).empty());
}

TEST(CameraRefinementTest, BumpedCamerasComeBackToTheirImages) {
  const Rig rig = MakeRig(6);
  // The calibration the capture came with: camera 2 tilted since, camera 4
  // moved, both by a few pixels' worth.
  std::vector<Camera> calibration = rig.cameras;
  calibration[2] = Bumped(rig.cameras[2], 0.15, Eigen::Vector3d::Zero());
  calibration[4] = Bumped(rig.cameras[4], 0.0, Eigen::Vector3d(0.0, 0.0, 12.0));
  ASSERT_GT(MedianDisagreement(calibration[2], rig.cameras[2], rig.truth), 2.0);
  ASSERT_GT(MedianDisagreement(calibration[4], rig.cameras[4], rig.truth), 1.0);

  const CameraRefinement r =
      RefineCameraPoses(calibration, rig.rendered.capture.frames, {}, {});
  ASSERT_TRUE(r.looked);
  ASSERT_TRUE(r.applied);
  ASSERT_EQ(r.cameras.size(), 6u);
  EXPECT_GT(r.before_px[2], 1.5);
  for (int c = 0; c < 6; ++c) {
    EXPECT_LT(r.after_px[c], 0.6) << c;
    // Every camera, the bumped ones too, projects the markers where the
    // camera that made the images did.
    EXPECT_LT(MedianDisagreement(r.cameras[c], rig.cameras[c], rig.truth), 0.5) << c;
    // Lens and name are the calibration's.
    EXPECT_EQ(r.cameras[c].name, calibration[c].name);
    EXPECT_EQ(r.cameras[c].K, calibration[c].K);
  }
  EXPECT_GT(r.moved_deg[2], 0.1);
  // (A shift across the line of sight is nearly a turn for markers metres
  // away: part of camera 4's comes back as one.)
  EXPECT_GT(r.moved_mm[4] + 4500.0 * r.moved_deg[4] * M_PI / 180.0, 8.0);
  EXPECT_EQ(CameraRefinementNotes(r, calibration).size(), 6u);
}

TEST(CameraRefinementTest, AWholeRigOffIsRefinedTooAndSwitchable) {
  const Rig rig = MakeRig(8);
  std::vector<Camera> calibration = rig.cameras;
  for (int c = 0; c < 8; ++c) {
    calibration[c] = Bumped(rig.cameras[c], 0.08 * ((c % 3) - 1),
                            Eigen::Vector3d(2.0 * (c % 2), -3.0 * (c % 3 == 0), 1.0));
  }
  const CameraRefinement r =
      RefineCameraPoses(calibration, rig.rendered.capture.frames, {}, {});
  ASSERT_TRUE(r.applied);
  for (int c = 0; c < 8; ++c) EXPECT_LT(r.after_px[c], 0.6) << c;

  CameraRefinementOptions off;
  off.enabled = false;
  const CameraRefinement none =
      RefineCameraPoses(calibration, rig.rendered.capture.frames, {}, off);
  EXPECT_FALSE(none.looked);
  EXPECT_FALSE(none.applied);
}

TEST(CameraRefinementTest, ABlindCameraIsKeptInTheRefinedRigsFrame) {
  Rig rig = MakeRig(6);
  for (auto& frame : rig.rendered.capture.frames) frame[5].clear();
  std::vector<Camera> calibration = rig.cameras;
  calibration[2] = Bumped(rig.cameras[2], 0.15, Eigen::Vector3d::Zero());
  const CameraRefinement r =
      RefineCameraPoses(calibration, rig.rendered.capture.frames, {}, {});
  ASSERT_TRUE(r.applied);
  EXPECT_EQ(r.images[5], 0);
  EXPECT_GT(r.images[2], 100);
  EXPECT_LT(MedianDisagreement(r.cameras[2], rig.cameras[2], rig.truth), 0.5);
  // The blind camera follows the rig's frame only (no image moved it): the
  // similarity that keeps the world the calibration's turns it a little.
  EXPECT_LT(MedianDisagreement(r.cameras[5], rig.cameras[5], rig.truth), 1.0);
  const std::vector<std::string> notes = CameraRefinementNotes(r, calibration);
  ASSERT_EQ(notes.size(), 6u);
  EXPECT_NE(notes[5].find("no marker images"), std::string::npos) << notes[5];
  EXPECT_NE(notes[2].find("pose refined"), std::string::npos) << notes[2];
}

TEST(CameraRefinementTest, TooFewMarkersOrCamerasLookAtNothing) {
  const Rig rig = MakeRig(6);
  std::vector<std::vector<std::vector<Eigen::Vector2d>>> empty(
      10, std::vector<std::vector<Eigen::Vector2d>>(6));
  EXPECT_FALSE(RefineCameraPoses(rig.cameras, empty, {}, {}).looked);
  const std::vector<Camera> two(rig.cameras.begin(), rig.cameras.begin() + 2);
  std::vector<std::vector<std::vector<Eigen::Vector2d>>> frames;
  for (const auto& f : rig.rendered.capture.frames) frames.push_back({f[0], f[1]});
  EXPECT_FALSE(RefineCameraPoses(two, frames, {}, {}).looked);
  EXPECT_FALSE(RefineCameraPoses(rig.cameras, {}, {}, {}).looked);
}

}  // namespace
}  // namespace skeltrack
