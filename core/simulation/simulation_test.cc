#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <set>

#include "core/io/capture.h"
#include "core/io/markerset.h"
#include "core/io/trajectory_io.h"
#include "core/io/truth.h"
#include "core/simulation/motion_generator.h"
#include "core/simulation/procedural_subject.h"
#include "core/simulation/rig.h"
#include "core/simulation/simulator.h"
#include "core/util/atomic_file.h"
#include "core/util/csv.h"
#include "core/util/error.h"
#include "core/util/resources.h"

namespace skeltrack {
namespace {

std::filesystem::path TmpDir(const std::string& name) {
  const auto dir =
      std::filesystem::path(SKELTRACK_TEST_TMP_DIR) / "simulation_test" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

SimulatorOptions CleanOptions() {
  SimulatorOptions o;
  o.centroid_noise_px = 0.0;
  o.dropout_probability = 0.0;
  o.random_ghosts_per_frame = 0.0;
  o.static_ghosts = 0;
  o.merge_distance_px = 0.0;
  o.split_probability = 0.0;
  return o;
}

struct Scene {
  ProceduralSubject subject;
  SubjectMotion motion;
  MarkerSet marker_set;
};

Scene MakeScene(MotionKind kind, double duration_s) {
  Scene scene;
  scene.subject = MakeDefaultSubject(SubjectOptions{});
  MotionOptions mo;
  mo.duration_s = duration_s;
  scene.motion =
      AnimateSubject(scene.subject, GenerateMotion(scene.subject, kind, mo), 100.0);
  scene.marker_set = scene.subject.ToMarkerSet();
  return scene;
}

std::vector<Camera> DefaultRig(const MarkerTrajectories& markers, int n = 8) {
  RigOptions rig;
  rig.num_cameras = n;
  return GenerateRig(ComputeMotionVolume(markers, DetectUpAxis(markers)), rig);
}

TEST(Rig, CamerasSurroundTheVolumeAtSeveralHeightsAndSeeItsCentre) {
  MotionVolume volume;
  volume.min_mm = Eigen::Vector3d(-1000, -800, 0);
  volume.max_mm = Eigen::Vector3d(1000, 800, 1800);
  volume.up_in_world = Eigen::Vector3d::UnitZ();
  RigOptions options;
  const std::vector<Camera> cameras = GenerateRig(volume, options);
  ASSERT_EQ(cameras.size(), 8u);
  std::set<long> heights;
  Eigen::Vector3d mean_center = Eigen::Vector3d::Zero();
  for (const Camera& c : cameras) {
    const Eigen::Vector3d center = c.CenterInWorld();
    mean_center += center / 8.0;
    heights.insert(std::lround(center.z() / 100.0));
    EXPECT_GT(std::hypot(center.x(), center.y()), 2500.0);
    // Every corner of the volume projects into the image.
    for (int corner = 0; corner < 8; ++corner) {
      Eigen::Vector3d p;
      for (int a = 0; a < 3; ++a)
        p[a] = (corner >> a) & 1 ? volume.max_mm[a] : volume.min_mm[a];
      const auto px = c.Project(p);
      ASSERT_TRUE(px.has_value());
      EXPECT_TRUE(c.InImage(*px)) << c.name << " corner " << corner;
    }
    EXPECT_LT(c.distortion[0], 0.0);
    EXPECT_GT(c.distortion[0], -0.1);
  }
  EXPECT_GE(heights.size(), 3u);
  // Cameras all around: their mean position is near the volume's axis.
  EXPECT_LT(std::hypot(mean_center.x(), mean_center.y()), 600.0);
  // Deterministic from the seed.
  const std::vector<Camera> again = GenerateRig(volume, options);
  EXPECT_TRUE(again[3].K.isApprox(cameras[3].K));
  options.seed = 2;
  const std::vector<Camera> other = GenerateRig(volume, options);
  EXPECT_FALSE(other[3].CenterInWorld().isApprox(cameras[3].CenterInWorld()));
  options.num_cameras = 40;
  EXPECT_FALSE(options.Check().empty());
}

TEST(Rig, DetectsTheVerticalAxisOfZUpAndYUpTrials) {
  const Scene scene = MakeScene(MotionKind::kWalk, 2.0);
  EXPECT_TRUE(DetectUpAxis(scene.motion.markers, &scene.marker_set)
                  .isApprox(Eigen::Vector3d::UnitZ()));
  // The same trial Y-up (as OpenSim TRC files are): (x, y, z) -> (x, z, -y).
  MarkerTrajectories y_up = scene.motion.markers;
  for (Eigen::Vector3d& p : y_up.positions_mm) p = Eigen::Vector3d(p.x(), p.z(), -p.y());
  EXPECT_TRUE(DetectUpAxis(y_up, &scene.marker_set).isApprox(Eigen::Vector3d::UnitY()));
  EXPECT_TRUE(DetectUpAxis(y_up).isApprox(Eigen::Vector3d::UnitY()));
  // Upside down: the marker set's joints give the sign.
  MarkerTrajectories z_down = scene.motion.markers;
  for (Eigen::Vector3d& p : z_down.positions_mm) p.z() = -p.z() + 500.0;
  EXPECT_TRUE(
      DetectUpAxis(z_down, &scene.marker_set).isApprox(-Eigen::Vector3d::UnitZ()));
}

TEST(Simulator, ProjectionOfTruthThroughTheWrittenCalibrationLandsOnTheCentroids) {
  const Scene scene = MakeScene(MotionKind::kKarate, 1.5);
  const std::vector<Camera> cameras = DefaultRig(scene.motion.markers);
  const Simulation sim = Simulate(scene.motion.markers, scene.marker_set, cameras,
                                  CleanOptions(), &scene.motion.joints);
  const auto dir = TmpDir("projection");
  WriteSimulation(dir, sim);
  const Capture capture = LoadCapture(dir);
  const MarkerTrajectories truth = ReadTruthMarkers(dir / "truth" / "markers.csv");
  std::vector<std::string> names;
  for (const Camera& c : capture.cameras) names.push_back(c.name);
  const TruthCentroids centroids =
      ReadTruthCentroids(dir / "truth" / "centroids.csv", names);
  ASSERT_EQ(capture.NumFrames(), 150);
  ASSERT_EQ(truth.NumMarkers(), 41);
  std::map<std::pair<int, int>, int> next;  // (frame, camera) -> row within it
  int checked = 0;
  for (const TruthCentroid& row : centroids.rows) {
    const int k = next[{row.frame, row.camera}]++;
    const CameraCentroids& list = capture.frames[row.frame][row.camera];
    ASSERT_LT(k, static_cast<int>(list.size()));
    EXPECT_NEAR((list[k] - row.position_px).norm(), 0.0, 2e-3);
    const int m = truth.Find(row.label);
    ASSERT_GE(m, 0) << row.label;
    const auto px = capture.cameras[row.camera].Project(truth.Position(row.frame, m));
    ASSERT_TRUE(px.has_value());
    EXPECT_NEAR((*px - row.position_px).norm(), 0.0, 2e-3) << row.label;
    ++checked;
  }
  for (const auto& [key, count] : next) {
    EXPECT_EQ(count, static_cast<int>(capture.frames[key.first][key.second].size()));
  }
  EXPECT_GT(checked, 150 * 8 * 15);
  // Seed: markers seen by two cameras in frame 0, at their truth positions.
  const std::vector<SeedMarker> seed = LoadSeed(dir / "seed.csv");
  EXPECT_GE(seed.size(), 35u);
  for (const SeedMarker& s : seed) {
    const int m = truth.Find(s.label);
    ASSERT_GE(m, 0);
    EXPECT_NEAR((s.position_mm - truth.Position(0, m)).norm(), 0.0, 1e-3);
  }
  EXPECT_EQ(LoadMarkerSet(dir / "markerset.toml").NumMarkers(), 41);
}

// One camera in front of the subject and one behind it, both at chest height.
std::vector<Camera> FrontAndBack(const Eigen::Vector3d& chest) {
  std::vector<Camera> cameras;
  for (double side : {1.0, -1.0}) {
    Camera c;
    c.name = side > 0 ? "front" : "back";
    c.width_px = 1280;
    c.height_px = 1024;
    c.K << 1000, 0, 639.5, 0, 1000, 511.5, 0, 0, 1;
    const Eigen::Vector3d center = chest + Eigen::Vector3d(side * 3500.0, 0, 300.0);
    c.cam_from_world_rotation = LookAtRotation(center, chest, Eigen::Vector3d::UnitZ());
    c.cam_from_world_translation_mm = -c.cam_from_world_rotation * center;
    cameras.push_back(c);
  }
  return cameras;
}

std::set<std::string> SeenBy(const Simulation& sim, int camera) {
  std::set<std::string> seen;
  for (const TruthCentroid& row : sim.truth_centroids.rows) {
    if (row.camera == camera) seen.insert(row.label);
  }
  return seen;
}

TEST(Simulator, TheTorsoHidesMarkersInFrontOfItFromACameraBehindTheSubject) {
  // Hands held before the belly (shoulders flexed and rotated in, elbows
  // bent), subject facing +x.
  const ProceduralSubject subject = MakeDefaultSubject(SubjectOptions{});
  const SkeletonDefinition& skeleton = *subject.skeleton;
  Eigen::VectorXd q = RestDofs(skeleton);
  for (const char* side : {"l_", "r_"}) {
    q[skeleton.FindDof(std::string(side) + "shoulder.flexion")] = 35.0 * M_PI / 180.0;
    q[skeleton.FindDof(std::string(side) + "shoulder.internal_rotation")] =
        60.0 * M_PI / 180.0;
    q[skeleton.FindDof(std::string(side) + "elbow.flexion")] = 90.0 * M_PI / 180.0;
  }
  q[2] = 1000.0;
  const SubjectMotion motion = AnimateSubject(subject, {q}, 100.0);
  const MarkerTrajectories& one = motion.markers;
  const JointStream& joints = motion.joints;
  const MarkerSet marker_set = subject.ToMarkerSet();
  for (const char* hand : {"LFIN", "RFIN", "LWRA", "RWRA"}) {
    const Eigen::Vector3d p = one.Position(0, one.Find(hand));
    ASSERT_LT(std::abs(p.y()), 110.0) << hand << " " << p.transpose();
    ASSERT_GT(p.x(), 100.0) << hand << " " << p.transpose();
  }
  const Eigen::Vector3d chest = one.Position(0, one.Find("STRN"));
  const std::vector<Camera> cameras = FrontAndBack(chest);

  SimulatorOptions occlusion_only = CleanOptions();
  occlusion_only.facing = false;
  const Simulation with = Simulate(one, marker_set, cameras, occlusion_only, &joints);
  const std::set<std::string> front = SeenBy(with, 0);
  const std::set<std::string> back = SeenBy(with, 1);
  for (const char* hand : {"LFIN", "RFIN", "LWRA", "RWRA"}) {
    EXPECT_TRUE(front.count(hand)) << hand << " hidden from the front camera";
    EXPECT_FALSE(back.count(hand)) << hand << " seen through the torso";
  }
  EXPECT_TRUE(back.count("C7"));
  EXPECT_TRUE(back.count("T10"));
  EXPECT_GT(with.stats.hidden_by_body, 0);

  SimulatorOptions none = occlusion_only;
  none.occlusion = false;
  const Simulation without = Simulate(one, marker_set, cameras, none, &joints);
  EXPECT_TRUE(SeenBy(without, 1).count("LFIN"));
  EXPECT_EQ(without.stats.hidden_by_body, 0);

  // Facing: the sternum marker faces the front camera, away from the back one.
  SimulatorOptions facing_only = CleanOptions();
  facing_only.occlusion = false;
  const Simulation facing = Simulate(one, marker_set, cameras, facing_only, &joints);
  EXPECT_TRUE(SeenBy(facing, 0).count("STRN"));
  EXPECT_FALSE(SeenBy(facing, 1).count("STRN"));
  EXPECT_FALSE(SeenBy(facing, 0).count("T10"));
  EXPECT_TRUE(SeenBy(facing, 1).count("T10"));
  EXPECT_GT(facing.stats.facing_away, 0);
}

TEST(Simulator, SeedsReproduceACaptureExactly) {
  const Scene scene = MakeScene(MotionKind::kJump, 1.0);
  const std::vector<Camera> cameras = DefaultRig(scene.motion.markers, 6);
  SimulatorOptions options;  // defaults: noise, dropout, ghosts, merges, splits
  options.random_ghosts_per_frame = 0.5;
  options.split_probability = 0.02;
  const Simulation a = Simulate(scene.motion.markers, scene.marker_set, cameras, options,
                                &scene.motion.joints);
  const Simulation b = Simulate(scene.motion.markers, scene.marker_set, cameras, options,
                                &scene.motion.joints);
  ASSERT_EQ(a.truth_centroids.rows.size(), b.truth_centroids.rows.size());
  for (size_t i = 0; i < a.truth_centroids.rows.size(); ++i) {
    ASSERT_EQ(a.truth_centroids.rows[i].position_px,
              b.truth_centroids.rows[i].position_px);
    ASSERT_EQ(a.truth_centroids.rows[i].label, b.truth_centroids.rows[i].label);
  }
  options.seed = 7;
  const Simulation c = Simulate(scene.motion.markers, scene.marker_set, cameras, options,
                                &scene.motion.joints);
  bool differs = c.truth_centroids.rows.size() != a.truth_centroids.rows.size();
  for (size_t i = 0; !differs && i < a.truth_centroids.rows.size(); ++i) {
    differs =
        a.truth_centroids.rows[i].position_px != c.truth_centroids.rows[i].position_px;
  }
  EXPECT_TRUE(differs);
  EXPECT_GT(a.stats.ghost_centroids, 0);
  EXPECT_GT(a.stats.split_centroids, 0);
  EXPECT_GT(a.stats.dropped, 0);
}

MarkerSet PelvisSet(const std::vector<std::string>& labels) {
  MarkerSet set;
  for (const std::string& l : labels) set.markers.push_back({l, "pelvis", ""});
  return set;
}

MarkerTrajectories Points(const std::vector<std::string>& labels,
                          const std::vector<std::vector<Eigen::Vector3d>>& frames) {
  MarkerTrajectories t;
  t.labels = labels;
  t.descriptions.assign(labels.size(), "");
  t.frame_rate_hz = 100.0;
  t.num_frames = static_cast<int>(frames.size());
  for (const auto& f : frames) {
    for (const auto& p : f) {
      t.positions_mm.push_back(p);
      t.valid.push_back(1);
      t.residuals.push_back(0.0f);
      t.camera_masks.push_back(0);
    }
  }
  return t;
}

TEST(Simulator, CloseBlobsMergeGapsGiveNoCentroidAndStaticGhostsAreConsistent) {
  const Eigen::Vector3d c(0, 0, 1000);
  MarkerTrajectories t =
      Points({"A", "B", "C"},
             {{c, c + Eigen::Vector3d(0, 0.5, 0.5), c + Eigen::Vector3d(0, 300, 0)},
              {c, c + Eigen::Vector3d(0, 0.5, 0.5), c + Eigen::Vector3d(0, 300, 0)}});
  t.valid[t.Index(1, 2)] = 0;  // C has a gap in frame 1
  const std::vector<Camera> cameras = FrontAndBack(c);
  SimulatorOptions options = CleanOptions();
  options.occlusion = false;
  options.facing = false;
  options.merge_distance_px = 2.0;
  options.static_ghosts = 2;
  options.static_ghost_visibility = 1.0;
  options.static_ghost_flicker = 0.0;
  const Simulation sim = Simulate(t, PelvisSet({"A", "B", "C"}), cameras, options);
  int merged = 0, c_rows = 0;
  std::map<int, int> ghosts_per_camera;
  for (const TruthCentroid& row : sim.truth_centroids.rows) {
    if (row.label == "merged:A+B") ++merged;
    EXPECT_NE(row.label, "A");
    EXPECT_NE(row.label, "B");
    if (row.label == "C") {
      EXPECT_EQ(row.frame, 0);
      ++c_rows;
    }
    if (row.label == "ghost") {
      // A static ghost lands exactly on the projection of its room position.
      double best = 1e9;
      for (const Eigen::Vector3d& g : sim.static_ghosts_in_world) {
        const auto px = cameras[row.camera].Project(g);
        if (px) best = std::min(best, (*px - row.position_px).norm());
      }
      EXPECT_LT(best, 1e-9);
      ++ghosts_per_camera[row.camera];
    }
  }
  EXPECT_EQ(merged, 4);  // 2 cameras x 2 frames
  EXPECT_EQ(c_rows, 2);  // frame 0 only, both cameras
  EXPECT_EQ(sim.stats.merged_centroids, 4);
  EXPECT_EQ(sim.static_ghosts_in_world.size(), 2u);
  int cameras_with_ghosts = 0;
  for (const auto& [camera, count] : ghosts_per_camera) cameras_with_ghosts += count > 0;
  EXPECT_EQ(cameras_with_ghosts, 2);
  const auto dir = TmpDir("gaps");
  WriteSimulation(dir, sim);
  const MarkerTrajectories truth = ReadTruthMarkers(dir / "truth" / "markers.csv");
  EXPECT_TRUE(truth.Valid(0, truth.Find("C")));
  EXPECT_FALSE(truth.Valid(1, truth.Find("C")));
}

TEST(Simulator, SelectTrialMarkersMatchesLabelsAfterTheSubjectPrefix) {
  MarkerTrajectories trial = Points({"male:LFHD", "male:RFHD", "male:EXTRA"},
                                    {{{1, 2, 3}, {4, 5, 6}, {7, 8, 9}},
                                     {{1, 2, 4}, {4, 5, 7}, {0, 0, 0}},
                                     {{1, 2, 5}, {4, 5, 8}, {7, 8, 9}}});
  MarkerSet set = PelvisSet({"LFHD", "RFHD", "LBHD"});
  std::vector<std::string> missing;
  const MarkerTrajectories out = SelectTrialMarkers(trial, &set, 1, 5, &missing);
  EXPECT_EQ(out.num_frames, 2);
  ASSERT_EQ(out.labels, (std::vector<std::string>{"LFHD", "RFHD"}));
  EXPECT_EQ(set.NumMarkers(), 2);
  EXPECT_EQ(missing, std::vector<std::string>{"LBHD"});
  EXPECT_EQ(out.Position(0, 1), Eigen::Vector3d(4, 5, 7));
  EXPECT_THROW(SelectTrialMarkers(trial, &set, 9, 1), InputError);
}

TEST(ProceduralSubject, MarkersStayRigidOnTheirSegmentsAndMotionsStayOnTheFloor) {
  const SubjectOptions so;
  const ProceduralSubject subject = MakeDefaultSubject(so);
  ASSERT_EQ(subject.markers.size(), 41u);
  EXPECT_TRUE(
      subject.bone_lengths_mm.isApprox(subject.skeleton->DefaultBoneLengths(1750.0)));
  for (MotionKind kind : {MotionKind::kCalibration, MotionKind::kKarate,
                          MotionKind::kJump, MotionKind::kWalk}) {
    const std::vector<Eigen::VectorXd> dofs =
        GenerateMotion(subject, kind, MotionOptions{});
    EXPECT_EQ(static_cast<int>(dofs.size()), std::lround(MotionDuration(kind) * 100.0));
    const SubjectMotion motion = AnimateSubject(subject, dofs, 100.0);
    double lowest = 1e9, highest = -1e9, max_step = 0.0;
    for (int f = 0; f < motion.markers.num_frames; ++f) {
      for (int m = 0; m < motion.markers.NumMarkers(); ++m) {
        const Eigen::Vector3d& p = motion.markers.Position(f, m);
        lowest = std::min(lowest, p.z());
        highest = std::max(highest, p.z());
        if (f > 0)
          max_step = std::max(max_step, (p - motion.markers.Position(f - 1, m)).norm());
        // Rigid attachment: the marker keeps its distance to its joint.
        const SubjectMarker& sm = subject.markers[m];
        EXPECT_NEAR((p - motion.poses[f].joint_in_world_mm[sm.joint_index]).norm(),
                    sm.offset_mm.norm(), 1e-6);
      }
    }
    EXPECT_GT(lowest, -20.0) << ToString(kind);
    EXPECT_LT(lowest, 60.0) << ToString(kind);
    EXPECT_GT(highest, 1600.0) << ToString(kind);
    EXPECT_LT(highest, 2400.0) << ToString(kind);
    // Fast but humanly possible: no marker faster than 15 m/s (a karate kick's foot).
    EXPECT_LT(max_step, 150.0) << ToString(kind);
    EXPECT_GT(max_step, 5.0) << ToString(kind);
  }
  // Variation: a taller subject with noise and wobble.
  SubjectOptions tall;
  tall.height_mm = 1900.0;
  tall.marker_placement_noise_mm = 5.0;
  tall.skin_wobble_mm = 3.0;
  const ProceduralSubject other = MakeDefaultSubject(tall);
  EXPECT_NEAR(other.bone_lengths_mm[0] / subject.bone_lengths_mm[0], 1900.0 / 1750.0,
              1e-9);
  const SubjectMotion wobbly = AnimateSubject(
      other, GenerateMotion(other, MotionKind::kJump, MotionOptions{}), 100.0);
  double spread = 0.0;
  const SubjectMarker& sm = other.markers[0];
  for (int f = 0; f < wobbly.markers.num_frames; ++f) {
    const double d = (wobbly.markers.Position(f, 0) -
                      wobbly.poses[f].joint_in_world_mm[sm.joint_index])
                         .norm();
    spread = std::max(spread, std::abs(d - sm.offset_mm.norm()));
  }
  EXPECT_GT(spread, 0.5);
  EXPECT_LT(spread, 3.0 * std::sqrt(3.0) + 1e-6);
}

TEST(ProceduralSubject, WritesSubjectTruth) {
  const Scene scene = MakeScene(MotionKind::kWalk, 0.5);
  const auto dir = TmpDir("subject");
  WriteSubjectTruth(dir, scene.subject, scene.motion, "walk");
  const std::string json = ReadFileToString(dir / "subject.json");
  EXPECT_NE(json.find("\"distance_to_joint_mm\""), std::string::npos);
  EXPECT_NE(json.find("\"length_mm\""), std::string::npos);
  const CsvTable joints = CsvTable::Read((dir / "joints.csv").string());
  EXPECT_EQ(joints.rows().size(), 50u * 15u);
}

// The CMU 41-marker template (helper "skeleton"'s resources/markersets/cmu41.toml),
// or the procedural subject's set, which uses the same CMU labels.
MarkerSet CmuMarkerSet() {
  const std::filesystem::path cmu = ResourceDir() / "markersets" / "cmu41.toml";
  return LoadMarkerSet(std::filesystem::exists(cmu)
                           ? cmu
                           : ResourceDir() / "subject" / "default_markerset.toml");
}

// CMU 135_02 (karate) in ../shared/data.
std::filesystem::path CmuKarateTrial() {
  return std::filesystem::path(SKELTRACK_SHARED_DATA_DIR) / "mocaprecovery_numediart" /
         "135_02.c3d";
}

TEST(Simulator, RealCmuKarateTrialHasPlausibleVisibility) {
  const std::filesystem::path trial_path = CmuKarateTrial();
  if (!std::filesystem::exists(trial_path))
    GTEST_SKIP() << "no shared data: " << trial_path;
  MarkerSet set = CmuMarkerSet();
  const MarkerTrajectories trial = ReadTrajectories(trial_path);
  const MarkerTrajectories markers = SelectTrialMarkers(trial, &set, 0, 600);
  EXPECT_GE(markers.NumMarkers(), 40);
  const Eigen::Vector3d up = DetectUpAxis(markers, &set);
  EXPECT_TRUE(up.isApprox(Eigen::Vector3d::UnitZ())) << up.transpose();
  RigOptions rig;
  const std::vector<Camera> cameras = GenerateRig(ComputeMotionVolume(markers, up), rig);
  const Simulation sim = Simulate(markers, set, cameras, SimulatorOptions{});
  const SimulationStats& s = sim.stats;
  EXPECT_EQ(s.marker_frames, 600 * markers.NumMarkers());
  EXPECT_LT(s.outside_image, s.marker_views / 100);
  const double hidden = static_cast<double>(s.hidden_by_body) / s.marker_views;
  const double facing = static_cast<double>(s.facing_away) / s.marker_views;
  // A body hides a few percent of the views; a marker faces about half of a
  // ring of cameras.
  EXPECT_GT(hidden, 0.01);
  EXPECT_LT(hidden, 0.25);
  EXPECT_GT(facing, 0.3);
  EXPECT_LT(facing, 0.65);
  EXPECT_GT(s.seen_by_2, 0.85);
  EXPECT_LT(s.seen_by_2, 0.999);
  EXPECT_GT(s.mean_cameras_per_marker, 2.5);
  EXPECT_LT(s.mean_cameras_per_marker, 7.5);
  EXPECT_GE(sim.seed.size(), 35u);
  // Every marker is reconstructible (>= 2 cameras) most of the time.
  for (size_t m = 0; m < s.marker_seen_by_2.size(); ++m) {
    EXPECT_GT(s.marker_seen_by_2[m], 0.5) << markers.labels[m];
  }
}

// A shiny floor: the markers up to floor_reflection_height_mm above the
// trial's ground plane (z = 0 here) show their mirror images, below it, to
// the cameras; the rest of the capture is as without it.
// The calibration written with the capture may be off from the rig that
// filmed it: the images are those of the true cameras, the calibration's
// cameras are each turned and moved within the bounds, lenses untouched.
TEST(Simulator, ACalibrationOffFromTheRigKeepsTheImages) {
  const Scene scene = MakeScene(MotionKind::kWalk, 1.0);
  const MarkerTrajectories& markers = scene.motion.markers;
  const std::vector<Camera> cameras =
      GenerateRig(ComputeMotionVolume(markers, Eigen::Vector3d::UnitZ()), RigOptions{});
  SimulatorOptions options = CleanOptions();
  const Simulation exact = Simulate(markers, scene.marker_set, cameras, options);
  options.calibration_error_deg = 0.2;
  options.calibration_error_mm = 5.0;
  const Simulation off = Simulate(markers, scene.marker_set, cameras, options);
  ASSERT_EQ(off.capture.frames.size(), exact.capture.frames.size());
  EXPECT_EQ(off.capture.frames, exact.capture.frames);
  ASSERT_EQ(off.capture.cameras.size(), cameras.size());
  double largest_shift_px = 0.0;
  for (size_t c = 0; c < cameras.size(); ++c) {
    const Camera& given = off.capture.cameras[c];
    EXPECT_EQ(exact.capture.cameras[c].cam_from_world_rotation,
              cameras[c].cam_from_world_rotation);
    EXPECT_EQ(given.K, cameras[c].K);
    EXPECT_EQ(given.name, cameras[c].name);
    EXPECT_LE((given.CenterInWorld() - cameras[c].CenterInWorld()).norm(), 5.0 + 1e-9);
    const Eigen::AngleAxisd turn(given.cam_from_world_rotation *
                                 cameras[c].cam_from_world_rotation.transpose());
    EXPECT_LE(turn.angle(), 0.2 * M_PI / 180.0 + 1e-12);
    for (int m = 0; m < markers.NumMarkers(); ++m) {
      if (!markers.Valid(0, m)) continue;
      const auto a = given.Project(markers.Position(0, m));
      const auto b = cameras[c].Project(markers.Position(0, m));
      if (a && b) largest_shift_px = std::max(largest_shift_px, (*a - *b).norm());
    }
  }
  EXPECT_GT(largest_shift_px, 0.5);
}

TEST(Simulator, AShinyFloorMirrorsTheMarkersNearIt) {
  const std::filesystem::path trial_path = CmuKarateTrial();
  if (!std::filesystem::exists(trial_path))
    GTEST_SKIP() << "no shared data: " << trial_path;
  MarkerSet set = CmuMarkerSet();
  const MarkerTrajectories markers =
      SelectTrialMarkers(ReadTrajectories(trial_path), &set, 0, 40);
  const Eigen::Vector3d up = DetectUpAxis(markers, &set);
  const std::vector<Camera> cameras =
      GenerateRig(ComputeMotionVolume(markers, up), RigOptions{});
  SimulatorOptions options = CleanOptions();
  const Simulation matte = Simulate(markers, set, cameras, options);
  options.floor_reflections = 1.0;
  const Simulation shiny = Simulate(markers, set, cameras, options);
  EXPECT_EQ(matte.stats.ghost_centroids, 0);
  EXPECT_GT(shiny.stats.ghost_centroids, 40 * 4);
  EXPECT_EQ(shiny.stats.seen, matte.stats.seen);
  for (const TruthCentroid& row : shiny.truth_centroids.rows) {
    if (row.label != "ghost") continue;
    // The image of a marker near the floor, mirrored in it.
    double best = 1e9;
    for (int m = 0; m < markers.NumMarkers(); ++m) {
      if (!markers.Valid(row.frame, m)) continue;
      Eigen::Vector3d p = markers.Position(row.frame, m);
      if (p.z() > options.floor_reflection_height_mm) continue;
      p.z() = -p.z();
      if (const auto px = cameras[row.camera].Project(p))
        best = std::min(best, (*px - row.position_px).norm());
    }
    EXPECT_LT(best, 1e-6) << "frame " << row.frame << " camera " << row.camera;
  }
}

TEST(Simulator, YUpTrcTrialIsFilmedAroundItsVerticalAxis) {
  const std::filesystem::path trial_path =
      std::filesystem::path(SKELTRACK_SHARED_DATA_DIR) / "btkdata" / "TRCSamples" /
      "MOTEK" / "ballet_reduced.trc";
  if (!std::filesystem::exists(trial_path))
    GTEST_SKIP() << "no shared data: " << trial_path;
  MarkerSet set = CmuMarkerSet();
  const MarkerTrajectories markers =
      SelectTrialMarkers(ReadTrajectories(trial_path), &set, 0, -1);
  const Eigen::Vector3d up = DetectUpAxis(markers, &set);
  EXPECT_TRUE(up.isApprox(Eigen::Vector3d::UnitY())) << up.transpose();
  const std::vector<Camera> cameras =
      GenerateRig(ComputeMotionVolume(markers, up), RigOptions{});
  // Cameras stand on a ring in the X-Z plane: their heights (Y) are rows above the floor.
  for (const Camera& c : cameras) EXPECT_GT(c.CenterInWorld().y(), 300.0) << c.name;
  const Simulation sim = Simulate(markers, set, cameras, SimulatorOptions{});
  EXPECT_GT(sim.stats.seen_by_2, 0.85);
  EXPECT_GT(sim.stats.hidden_by_body, 0);
}

}  // namespace
}  // namespace skeltrack
