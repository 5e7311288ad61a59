#include "core/reconstruction/reconstructor.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <map>
#include <set>

#include "core/reconstruction/synthetic_scene.h"

namespace skeltrack {
namespace {

// The truth label of a point: the label of the majority of its centroids
// (-1 for a ghost), or -2 when there is no majority (a wrong stereo match).
// `foreign` counts centroids not of that label (a ghost or another marker
// that happened to lie within the re-projection tolerance).
int PointLabel(const ReconstructedPoint& point,
               const std::vector<std::vector<int>>& labels, int* foreign = nullptr) {
  std::map<int, int> votes;
  for (const CentroidRef& ref : point.centroids) ++votes[labels[ref.camera][ref.index]];
  int best = -2, best_votes = 0;
  for (const auto& [label, n] : votes) {
    if (n > best_votes) {
      best = label;
      best_votes = n;
    }
  }
  if (2 * best_votes <= point.NumCameras()) return -2;
  if (foreign != nullptr) *foreign += point.NumCameras() - best_votes;
  return best;
}

// How many cameras see marker m in the frame.
int CamerasSeeing(const std::vector<std::vector<int>>& labels, int m) {
  int n = 0;
  for (const auto& camera_labels : labels) {
    n += std::count(camera_labels.begin(), camera_labels.end(), m) > 0 ? 1 : 0;
  }
  return n;
}

struct Scene {
  std::vector<Camera> cameras;
  std::vector<std::vector<Eigen::Vector3d>> truth;
  RenderedScene rendered;
};

Scene MakeScene(int markers, int cameras, int frames, const RenderOptions& render,
                uint32_t seed) {
  Scene s;
  s.cameras = MakeCameraRing(cameras);
  s.truth = MakeSmoothMotion(markers, frames, 100.0, seed);
  s.rendered = RenderCentroids(s.cameras, s.truth, 100.0, render);
  return s;
}

TEST(ReconstructorTest, TriangulatesNoiseFreePointsExactly) {
  const std::vector<Camera> cameras = MakeCameraRing(6);
  const Reconstructor reconstructor(cameras, {});
  const Eigen::Vector3d point(210.0, -330.0, 1450.0);
  std::vector<CameraCentroids> frame(6);
  for (int c = 0; c < 6; ++c) frame[c].push_back(*cameras[c].Project(point));
  const FrameObservations obs = MakeFrameObservations(cameras, frame, 0);
  const auto result = reconstructor.Triangulate(obs, {{0, 0}, {2, 0}, {3, 0}, {5, 0}});
  ASSERT_TRUE(result.has_value());
  EXPECT_LT((result->position_in_world_mm - point).norm(), 1e-6);
  EXPECT_LT(result->residual_px, 1e-6);
  EXPECT_EQ(result->origin, PointOrigin::kTrinocular);
  // Two views: binocular.
  const auto two = reconstructor.Triangulate(obs, {{1, 0}, {4, 0}});
  ASSERT_TRUE(two.has_value());
  EXPECT_EQ(two->origin, PointOrigin::kBinocular);
  EXPECT_LT((two->position_in_world_mm - point).norm(), 1e-6);
}

// Full stereo matching on a noisy scene with random and static ghosts: every
// marker seen by >= 3 cameras is found, every point's centroids come from one
// marker, the static ghost (which triangulates consistently) is a point but
// random ghosts are not, and each centroid is used at most once.
TEST(ReconstructorTest, ReconstructsNoisySceneWithGhosts) {
  RenderOptions render;
  render.noise_px = 0.2;
  render.dropout_probability = 0.05;
  render.random_ghosts_per_camera = 4;
  render.static_ghosts_mm = {Eigen::Vector3d(1500.0, 1500.0, 50.0)};
  const Scene s = MakeScene(41, 8, 5, render, 3);
  const Reconstructor reconstructor(s.cameras, {});
  int found = 0, expected = 0, wrong = 0, static_ghost = 0, random_ghost = 0, foreign = 0;
  int centroids_used = 0;
  for (int f = 0; f < 5; ++f) {
    const FrameObservations obs =
        MakeFrameObservations(s.cameras, s.rendered.capture.frames[f], f);
    CentroidOwners owners = obs.EmptyOwners();
    std::vector<ReconstructedPoint> points;
    reconstructor.MatchStereo(obs, /*binocular=*/false, &points, &owners);
    std::set<int> labels_found;
    for (const ReconstructedPoint& p : points) {
      EXPECT_GE(p.NumCameras(), 3);
      EXPECT_LE(p.residual_px, reconstructor.options().max_residual_px);
      const int label = PointLabel(p, s.rendered.labels[f], &foreign);
      centroids_used += p.NumCameras();
      if (label == -2) {
        ++wrong;
      } else if (label >= 0) {
        labels_found.insert(label);
        EXPECT_LT((p.position_in_world_mm - s.truth[f][label]).norm(), 3.0);
      } else if ((p.position_in_world_mm - render.static_ghosts_mm[0]).norm() < 3.0) {
        ++static_ghost;
      } else {
        ++random_ghost;
      }
    }
    for (int m = 0; m < 41; ++m) {
      if (CamerasSeeing(s.rendered.labels[f], m) >= 3) {
        ++expected;
        found += labels_found.count(m) ? 1 : 0;
      }
    }
    // Owners are consistent with the points.
    for (size_t p = 0; p < points.size(); ++p) {
      for (const CentroidRef& ref : points[p].centroids) {
        EXPECT_EQ(owners[ref.camera][ref.index], static_cast<int>(p));
      }
    }
  }
  EXPECT_GE(expected, 5 * 38);
  EXPECT_EQ(found, expected);
  EXPECT_EQ(wrong, 0);
  // Stray centroids taken in by re-projection: well under 1 %.
  EXPECT_LT(foreign, centroids_used / 100);
  EXPECT_EQ(static_ghost, 5);
  EXPECT_LE(random_ghost, 1);
}

// Two markers on one epipolar plane of cameras 0 and 1: each falls in the
// other's band in that pair, so the pair alone is ambiguous; the residual
// over all cameras resolves it and both are found, correctly matched.
TEST(ReconstructorTest, ResolvesAmbiguousEpipolarBand) {
  const std::vector<Camera> cameras = MakeCameraRing(4);
  const Eigen::Vector3d c0 = cameras[0].CenterInWorld();
  const Eigen::Vector3d c1 = cameras[1].CenterInWorld();
  const Eigen::Vector3d p1(0.0, 0.0, 1000.0);
  // A second point in the plane (c0, c1, p1), 150 mm away.
  const Eigen::Vector3d normal = (c1 - c0).cross(p1 - c0).normalized();
  const Eigen::Vector3d in_plane = normal.cross(c1 - c0).normalized();
  const Eigen::Vector3d p2 = p1 + 150.0 * in_plane;
  ASSERT_LT(std::abs((p2 - c0).dot(normal)), 1e-9);
  const RenderedScene scene = RenderCentroids(cameras, {{p1, p2}}, 100.0, {});
  const FrameObservations obs =
      MakeFrameObservations(cameras, scene.capture.frames[0], 0);
  // The pair (0, 1) is ambiguous: both centroids of 1 in the band.
  const CameraPairGeometry pair =
      CameraPairGeometry::Make(cameras[0], cameras[1], 0, 1, 2.0);
  const EpipolarIndex index(pair, obs.normalized[1]);
  int in_band = 0;
  index.ForEachInBand(obs.normalized[0][0], [&](int) { ++in_band; });
  EXPECT_EQ(in_band, 2);

  const Reconstructor reconstructor(cameras, {});
  CentroidOwners owners = obs.EmptyOwners();
  std::vector<ReconstructedPoint> points;
  const StereoStats stats = reconstructor.MatchStereo(obs, false, &points, &owners);
  ASSERT_EQ(points.size(), 2u);
  for (const ReconstructedPoint& p : points) {
    EXPECT_NE(PointLabel(p, scene.labels[0]), -2);
    const double d = std::min((p.position_in_world_mm - p1).norm(),
                              (p.position_in_world_mm - p2).norm());
    EXPECT_LT(d, 2.0);
  }
  EXPECT_GT(stats.band_candidates, stats.immediate);
}

// A marker seen by two cameras only is missed by the trinocular pass and found
// by the binocular one, marked binocular.
TEST(ReconstructorTest, BinocularFallbackFindsTwoCameraMarker) {
  const std::vector<Camera> cameras = MakeCameraRing(6);
  const Eigen::Vector3d a(0.0, 0.0, 1000.0), b(300.0, 100.0, 1200.0);
  RenderOptions render;
  render.noise_px = 0.0;
  RenderedScene scene = RenderCentroids(cameras, {{a, b}}, 100.0, render);
  // Hide b from every camera but 1 and 3.
  for (int c = 0; c < 6; ++c) {
    if (c == 1 || c == 3) continue;
    auto& pixels = scene.capture.frames[0][c];
    auto& labels = scene.labels[0][c];
    for (int i = static_cast<int>(labels.size()) - 1; i >= 0; --i) {
      if (labels[i] == 1) {
        pixels.erase(pixels.begin() + i);
        labels.erase(labels.begin() + i);
      }
    }
  }
  const FrameObservations obs =
      MakeFrameObservations(cameras, scene.capture.frames[0], 0);
  const Reconstructor reconstructor(cameras, {});
  CentroidOwners owners = obs.EmptyOwners();
  std::vector<ReconstructedPoint> points;
  reconstructor.MatchStereo(obs, false, &points, &owners);
  ASSERT_EQ(points.size(), 1u);
  EXPECT_LT((points[0].position_in_world_mm - a).norm(), 1.0);
  EXPECT_EQ(points[0].NumCameras(), 6);
  reconstructor.MatchStereo(obs, true, &points, &owners);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[1].origin, PointOrigin::kBinocular);
  EXPECT_EQ(points[1].NumCameras(), 2);
  EXPECT_LT((points[1].position_in_world_mm - b).norm(), 1.0);
}

// One marker split into two points from disjoint cameras (as a split blob or
// two pairs would make) merges into one point with all cameras.
TEST(ReconstructorTest, MergesDuplicates) {
  const std::vector<Camera> cameras = MakeCameraRing(6);
  const Eigen::Vector3d a(50.0, 20.0, 1100.0), b(400.0, 0.0, 900.0);
  RenderOptions render;
  render.noise_px = 0.2;
  const RenderedScene scene = RenderCentroids(cameras, {{a, b}}, 100.0, render);
  const FrameObservations obs =
      MakeFrameObservations(cameras, scene.capture.frames[0], 0);
  auto index_of = [&](int c, int m) {
    const auto& l = scene.labels[0][c];
    return static_cast<int>(std::find(l.begin(), l.end(), m) - l.begin());
  };
  const Reconstructor reconstructor(cameras, {});
  CentroidOwners owners = obs.EmptyOwners();
  std::vector<ReconstructedPoint> points;
  for (const std::vector<int>& cams :
       {std::vector<int>{0, 1, 2}, std::vector<int>{3, 4, 5}}) {
    std::vector<CentroidRef> refs;
    for (int c : cams) refs.push_back({c, index_of(c, 0)});
    Reconstructor::AddPoint(*reconstructor.Triangulate(obs, refs), &points, &owners);
  }
  {
    std::vector<CentroidRef> refs;
    for (int c = 0; c < 6; ++c) refs.push_back({c, index_of(c, 1)});
    Reconstructor::AddPoint(*reconstructor.Triangulate(obs, refs), &points, &owners);
  }
  int merged = 0;
  const std::vector<int> map =
      reconstructor.MergeDuplicates(obs, &points, &owners, &merged);
  EXPECT_EQ(merged, 1);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(map[0], map[1]);
  EXPECT_NE(map[0], map[2]);
  EXPECT_EQ(points[map[0]].NumCameras(), 6);
  EXPECT_LT((points[map[0]].position_in_world_mm - a).norm(), 1.0);
  for (int c = 0; c < 6; ++c) EXPECT_EQ(owners[c][index_of(c, 0)], map[0]);
}

// A two-camera point made of one marker's image and another's (which a
// point of three cameras re-projects onto) is removed and its centroids
// freed; a right two-camera point and the big point stay.
TEST(ReconstructorTest, DropsTwoCameraPointsMadeOfAnotherMarkersImage) {
  const std::vector<Camera> cameras = MakeCameraRing(6);
  const Eigen::Vector3d a(50.0, 20.0, 1100.0), b(400.0, 0.0, 900.0),
      c(-300.0, 250.0, 1300.0);
  RenderOptions render;
  render.noise_px = 0.2;
  const RenderedScene scene = RenderCentroids(cameras, {{a, b, c}}, 100.0, render);
  const FrameObservations obs =
      MakeFrameObservations(cameras, scene.capture.frames[0], 0);
  auto index_of = [&](int camera, int m) {
    const auto& l = scene.labels[0][camera];
    return static_cast<int>(std::find(l.begin(), l.end(), m) - l.begin());
  };
  const Reconstructor reconstructor(cameras, {});
  CentroidOwners owners = obs.EmptyOwners();
  std::vector<ReconstructedPoint> points;
  // 0: a from cameras 0-2.
  Reconstructor::AddPoint(
      *reconstructor.Triangulate(
          obs, {{0, index_of(0, 0)}, {1, index_of(1, 0)}, {2, index_of(2, 0)}}),
      &points, &owners);
  // 1: b's image in camera 1 paired with a's in camera 4.
  ReconstructedPoint wrong;
  wrong.position_in_world_mm = b;
  wrong.centroids = {{1, index_of(1, 1)}, {4, index_of(4, 0)}};
  wrong.origin = PointOrigin::kBinocular;
  Reconstructor::AddPoint(wrong, &points, &owners);
  // 2: c from cameras 2 and 5.
  Reconstructor::AddPoint(
      *reconstructor.Triangulate(obs, {{2, index_of(2, 2)}, {5, index_of(5, 2)}}),
      &points, &owners);

  ReconstructionOptions off;
  off.foreign_pair_px = 0.0;
  std::vector<ReconstructedPoint> untouched = points;
  CentroidOwners untouched_owners = owners;
  std::vector<int> map;
  EXPECT_EQ(Reconstructor(cameras, off)
                .DropForeignPairs(obs, &untouched, &untouched_owners, &map),
            0);
  EXPECT_EQ(untouched.size(), 3u);
  EXPECT_EQ(map, (std::vector<int>{0, 1, 2}));

  EXPECT_EQ(reconstructor.DropForeignPairs(obs, &points, &owners, &map), 1);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(map, (std::vector<int>{0, -1, 1}));
  EXPECT_EQ(owners[1][index_of(1, 1)], -1);
  EXPECT_EQ(owners[4][index_of(4, 0)], -1);
  EXPECT_EQ(owners[2][index_of(2, 2)], 1);
  EXPECT_EQ(owners[5][index_of(5, 2)], 1);
  EXPECT_EQ(owners[0][index_of(0, 0)], 0);
  EXPECT_LT((points[1].position_in_world_mm - c).norm(), 1.0);
}

// Reconstruction from a prediction 15 mm off finds the marker and not its
// neighbour 60 mm away; a prediction far from anything finds nothing.
TEST(ReconstructorTest, ReconstructsNearAPrediction) {
  const std::vector<Camera> cameras = MakeCameraRing(8);
  const Eigen::Vector3d a(0.0, 0.0, 1000.0), b(60.0, 0.0, 1000.0);
  RenderOptions render;
  render.noise_px = 0.2;
  const RenderedScene scene = RenderCentroids(cameras, {{a, b}}, 100.0, render);
  const FrameObservations obs =
      MakeFrameObservations(cameras, scene.capture.frames[0], 0);
  const Reconstructor reconstructor(cameras, {});
  const CentroidOwners owners = obs.EmptyOwners();
  const auto near = reconstructor.ReconstructNear(
      obs, a + Eigen::Vector3d(-8.0, 10.0, 5.0), 25.0, owners);
  ASSERT_TRUE(near.has_value());
  EXPECT_LT((near->position_in_world_mm - a).norm(), 1.0);
  EXPECT_EQ(near->origin, PointOrigin::kTracked);
  EXPECT_EQ(PointLabel(*near, scene.labels[0]), 0);
  EXPECT_FALSE(
      reconstructor
          .ReconstructNear(obs, Eigen::Vector3d(800.0, 800.0, 300.0), 25.0, owners)
          .has_value());
}

// A camera of a short focal length (a VGA sensor) has its pixel tolerances
// scaled down: a third camera's centroid 1.6 px off the point two cameras
// give joins it at 1000 px focal length, not at 400 px (1.6 px there is the
// image of a neighbour ~12 mm away at 3 m), unless the scaling is off.
TEST(ReconstructorTest, ShortFocalLengthsTightenThePixelTolerances) {
  const Eigen::Vector3d point(120.0, -80.0, 1200.0);
  auto cameras_with_focal = [](double focal_px) {
    std::vector<Camera> cameras = MakeCameraRing(4);
    for (Camera& camera : cameras) camera.K(0, 0) = camera.K(1, 1) = focal_px;
    return cameras;
  };
  auto cameras_of_point = [&](double focal_px, const ReconstructionOptions& options) {
    const std::vector<Camera> cameras = cameras_with_focal(focal_px);
    std::vector<CameraCentroids> frame(4);
    for (int c = 0; c < 3; ++c) frame[c].push_back(*cameras[c].Project(point));
    frame[2][0] += Eigen::Vector2d(1.6, 0.0);
    const FrameObservations obs = MakeFrameObservations(cameras, frame, 0);
    const Reconstructor reconstructor(cameras, options);
    const auto built = reconstructor.BuildPoint(obs, {{0, 0}, {1, 0}}, obs.EmptyOwners());
    return built ? built->NumCameras() : 0;
  };
  ReconstructionOptions off;
  off.tolerance_focal_px = 0.0;
  EXPECT_EQ(cameras_of_point(1000.0, {}), 3);
  EXPECT_EQ(cameras_of_point(400.0, off), 3);
  EXPECT_EQ(cameras_of_point(400.0, {}), 2);

  const Reconstructor vga(cameras_with_focal(400.0), {});
  EXPECT_NEAR(vga.ToleranceScale(0), 400.0 / 650.0, 1e-12);
  EXPECT_NEAR(vga.ResidualLimitPx({{0, 0}, {1, 0}}), 1.5 * 400.0 / 650.0, 1e-12);
  EXPECT_DOUBLE_EQ(Reconstructor(cameras_with_focal(200.0), {}).ToleranceScale(1), 0.5);
  EXPECT_DOUBLE_EQ(Reconstructor(cameras_with_focal(900.0), {}).ToleranceScale(1), 1.0);
}

TEST(ReconstructorTest, OptionsCheckNamesBadField) {
  ReconstructionOptions options;
  EXPECT_EQ(options.Check(), "");
  options.epipolar_band_px = -1.0;
  EXPECT_NE(options.Check().find("epipolar-band"), std::string::npos);
}

}  // namespace
}  // namespace skeltrack
