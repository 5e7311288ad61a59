// QtTest: the fitted skeleton in the studio. The rays of a synthetic marker
// classified by core's visibility and occlusion tests (seen, occluded with
// the solid hit, faces away, not seen, out of view) and drawn; a `track
// --model` result opened in the main window draws every bone and solid; a
// gap filled by the skeleton prediction (undoable, replayed from the log);
// export to C3D, TRC, BVH and markers.csv read back; the run dialog running
// `track --model` and `calibrate`.
#include <QVTKOpenGLNativeWidget.h>

#include <QUndoStack>
#include <QtTest/QtTest>
#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "core/io/trajectory_io.h"
#include "core/pipeline/session.h"
#include "core/simulation/rig.h"
#include "core/skeleton/bvh.h"
#include "core/skeleton/skeleton.h"
#include "core/util/atomic_file.h"
#include "ui/calibration_dialog.h"
#include "ui/main_window.h"
#include "ui/scene_view.h"
#include "ui/skeleton_motion.h"
#include "ui/studio_fixture.h"
#include "ui/track_run_dialog.h"

Q_DECLARE_METATYPE(std::shared_ptr<const skeltrack::ui::ResultSnapshot>)

namespace skeltrack::ui {

namespace fs = std::filesystem;

namespace {

Camera LookingAt(const std::string& name, const Eigen::Vector3d& center,
                 const Eigen::Vector3d& target) {
  Camera camera;
  camera.name = name;
  camera.width_px = 1280;
  camera.height_px = 960;
  camera.K << 900, 0, 640, 0, 900, 480, 0, 0, 1;
  camera.cam_from_world_rotation =
      LookAtRotation(center, target, Eigen::Vector3d::UnitZ());
  camera.cam_from_world_translation_mm = -camera.cam_from_world_rotation * center;
  return camera;
}

double DistanceToSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                         const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

fs::path Scratch(const std::string& name) {
  const fs::path dir = fs::path(SKELTRACK_TEST_TMP_DIR) / "skeleton_view_test" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

}  // namespace

class SkeletonViewTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() {
    // Under the name the signal declares it with.
    qRegisterMetaType<std::shared_ptr<const ResultSnapshot>>(
        "std::shared_ptr<const ResultSnapshot>");
    fixture_ = WriteSkeletonFixture(fs::path(SKELTRACK_TEST_TMP_DIR) /
                                    "skeleton_view_test" / "fixture");
  }

  // A marker on the inside of the left shank in the rest pose: the right
  // shank stands between it and a camera on the subject's right.
  void RayStatesOfASyntheticOccludedMarker() {
    const SkeletonDefinition& skeleton = DefaultSkeleton();
    auto model = std::make_shared<CalibrationModel>();
    model->skeleton_name = skeleton.name();
    model->height_mm = 1750.0;
    const Eigen::VectorXd lengths = skeleton.DefaultBoneLengths(1750.0);
    for (int b = 0; b < skeleton.NumBones(); ++b) {
      model->bone_names.push_back(skeleton.bones()[b].name);
      model->bone_lengths_mm.push_back(lengths[b]);
    }
    const int l_shank = skeleton.FindSegment("l_shank");
    const int r_shank = skeleton.FindSegment("r_shank");
    QVERIFY(l_shank >= 0 && r_shank >= 0);
    MarkerAttachment shin;
    shin.label = "LSHIN";
    shin.joint = skeleton.FindJoint("l_knee");
    shin.segment = l_shank;
    model->marker_model.markers.push_back(shin);
    Eigen::VectorXd dofs = RestDofs(skeleton);
    dofs[2] = 950.0;
    const auto motion = MakeSkeletonMotion(model, {dofs}, {"LSHIN"});
    QCOMPARE(motion->NumFrames(), 1);
    QVERIFY(motion->poses[0].has_value());
    const BodySolid* left = nullptr;
    const BodySolid* right = nullptr;
    for (const BodySolid& s : motion->solids[0].solids) {
      if (s.segment == l_shank) left = &s;
      if (s.segment == r_shank) right = &s;
    }
    QVERIFY(left && right);
    const Eigen::Vector3d ql = 0.5 * (left->a_in_world_mm + left->b_in_world_mm);
    const Eigen::Vector3d qr = 0.5 * (right->a_in_world_mm + right->b_in_world_mm);
    const Eigen::Vector3d axis = (left->b_in_world_mm - left->a_in_world_mm).normalized();
    Eigen::Vector3d inward = qr - ql;
    inward = (inward - inward.dot(axis) * axis).normalized();
    const Eigen::Vector3d p = ql + (left->radius_mm + 10.0) * inward;
    const Eigen::Vector3d forward = Eigen::Vector3d::UnitX();

    auto snapshot = std::make_shared<CaptureSnapshot>();
    snapshot->capture.name = "synthetic";
    snapshot->capture.cameras = {
        LookingAt("seen", p - 3000.0 * forward, p),
        LookingAt("occluded", p + 4000.0 * (qr - p).normalized(), p),
        LookingAt("away", p - 4000.0 * inward, p),
        LookingAt("free", p + 4000.0 * forward, p),
        LookingAt("elsewhere", p + 4000.0 * forward, p + 9000.0 * forward)};
    snapshot->capture.frames.assign(1, std::vector<CameraCentroids>(5));
    auto track = std::make_shared<TrackResult>();
    track->labels = {"LSHIN"};
    for (const Camera& c : snapshot->capture.cameras)
      track->camera_names.push_back(c.name);
    track->Resize(1);
    track->At(0, 0).position_mm = p;
    track->At(0, 0).source = MarkerSource::kMonocular;
    track->At(0, 0).cameras = {0};
    snapshot->scene = EstimateSceneFrame(snapshot->capture, track.get(), nullptr);
    const auto result = MakeResultSnapshot(track, snapshot->capture);

    const MarkerRays rays = ClassifyMarkerRays(*snapshot, *result, 0, 0, motion.get());
    const std::vector<RayVisibility> expected = {
        RayVisibility::kSeen, RayVisibility::kOccluded, RayVisibility::kFacesAway,
        RayVisibility::kNotSeen, RayVisibility::kOutOfView};
    QCOMPARE(rays.visibility.size(), expected.size());
    for (size_t c = 0; c < expected.size(); ++c) {
      QVERIFY2(
          rays.visibility[c] == expected[c],
          qPrintable(QStringLiteral("camera %1: %2")
                         .arg(c)
                         .arg(QString::fromStdString(ToString(rays.visibility[c])))));
    }
    QCOMPARE(rays.hit_segment[1], r_shank);
    QVERIFY(rays.solid_hit_in_world[1].has_value());
    // The hit lies on the right shank's surface, between marker and camera.
    const Eigen::Vector3d hit = *rays.solid_hit_in_world[1];
    QVERIFY(std::abs(DistanceToSegment(hit, right->a_in_world_mm, right->b_in_world_mm) -
                     right->radius_mm) < 1.0);
    QVERIFY((hit - p).norm() < (qr - p).norm());
    for (size_t c : {size_t{0}, size_t{2}, size_t{3}, size_t{4}}) {
      QCOMPARE(rays.hit_segment[c], -1);
    }
    // Without a skeleton only what the cameras and images say is known.
    const MarkerRays bare = ClassifyMarkerRays(*snapshot, *result, 0, 0, nullptr);
    QVERIFY(bare.visibility[1] == RayVisibility::kNotSeen);
    QVERIFY(bare.visibility[2] == RayVisibility::kNotSeen);
    QVERIFY(bare.visibility[4] == RayVisibility::kOutOfView);

    // Drawn: every bone, every solid, the hit solid highlighted.
    SceneView view;
    view.resize(640, 480);
    view.show();
    QVERIFY(QTest::qWaitForWindowExposed(&view));
    view.SetCapture(snapshot);
    view.SetResult(result);
    view.SetSkeleton(motion);
    DisplayState state;
    state.selected_label = 0;
    view.ShowFrame(state);
    QCOMPARE(view.DrawnBoneCount(), skeleton.NumBones());
    QCOMPARE(view.DrawnSolidCount(), static_cast<int>(motion->solids[0].solids.size()));
    QCOMPARE(view.HighlightedSolidCount(), 1);
    QVERIFY(view.DrawnRays().visibility == expected);
    state.selected_label = -1;
    view.ShowFrame(state);
    QCOMPARE(view.HighlightedSolidCount(), 0);
    view.SetSkeletonVisible(false);
    view.ShowFrame(state);
    QCOMPARE(view.DrawnBoneCount(), 0);
  }

  void ModelResultDrawsTheSkeleton() {
    MainWindow window;
    window.show();
    QSignalSpy loaded(&window, &MainWindow::Loaded);
    window.OpenPath(fixture_.capture_dir);
    QVERIFY(loaded.wait(30000));
    QVERIFY(window.result());
    const auto skeleton = window.skeleton();
    QVERIFY(skeleton);
    QVERIFY(skeleton->model);
    QCOMPARE(fs::canonical(skeleton->model_path), fs::canonical(fixture_.model_path));
    QCOMPARE(skeleton->NumFrames(), window.result()->result->num_frames);
    // Postures from the first fit on: every frame after the first few.
    const int frame = window.result()->result->num_frames / 2;
    QVERIFY(skeleton->poses[frame].has_value());
    window.SetFrame(frame);
    window.RedrawNow();
    QCOMPARE(window.scene_view()->DrawnBoneCount(), DefaultSkeleton().NumBones());
    QCOMPARE(window.scene_view()->DrawnSolidCount(),
             static_cast<int>(skeleton->solids[frame].solids.size()));
    QVERIFY(window.scene_view()->DrawnSolidCount() >= 10);
    // The fitted skeleton is where the subject is: every tracked marker lies
    // near a bone.
    const TrackResult& track = *window.result()->result;
    const BodyPose& body = *skeleton->bodies[frame];
    for (int l = 0; l < track.NumLabels(); ++l) {
      const LabelledPoint& point = track.At(frame, l);
      if (point.source == MarkerSource::kMissing) continue;
      double nearest = 1e9;
      for (const BodyPose::Bone& bone : body.bones) {
        nearest = std::min(
            nearest,
            DistanceToSegment(point.position_mm, bone.from_in_world, bone.to_in_world));
      }
      QVERIFY2(nearest < 200.0, track.labels[l].c_str());
    }
    // The selected marker's rays: one per camera, some seen.
    window.SelectLabel(track.FindLabel("LKNE"));
    window.RedrawNow();
    const MarkerRays& rays = window.scene_view()->DrawnRays();
    QCOMPARE(rays.visibility.size(), size_t{8});
    QVERIFY(std::count(rays.visibility.begin(), rays.visibility.end(),
                       RayVisibility::kSeen) >= 2);
  }

  // A capture without a result but with MODEL.json beside it (the demo's
  // first open): tracked in the background with the skeleton, drawn.
  void FirstOpenTracksWithTheModel() {
    const fs::path dir = Scratch("first_open");
    fs::copy(fixture_.capture_dir, dir / "karate", fs::copy_options::recursive);
    fs::remove_all(dir / "karate" / "out");
    fs::copy_file(fixture_.model_path, dir / "MODEL.json");
    MainWindow window;
    window.show();
    QSignalSpy loaded(&window, &MainWindow::Loaded);
    window.OpenPath(dir / "karate");
    QVERIFY(loaded.wait(30000));
    QVERIFY(!window.result());
    QSignalSpy tracked(&window, &MainWindow::TrackFinished);
    QSignalSpy skeleton(&window, &MainWindow::SkeletonLoaded);
    window.TrackInBackground();
    QVERIFY(tracked.wait(60000));
    QVERIFY(tracked.front().front().toBool());
    QVERIFY(fs::is_regular_file(dir / "karate" / "out" / "skeleton.bvh"));
    while (skeleton.isEmpty() || !skeleton.back().front().toBool()) {
      QVERIFY(skeleton.wait(30000));
    }
    QVERIFY(window.skeleton() && window.skeleton()->model);
    window.SetFrame(60);
    window.RedrawNow();
    QCOMPARE(window.scene_view()->DrawnBoneCount(), DefaultSkeleton().NumBones());
  }

  void FillGapFromSkeletonPrediction() {
    MainWindow window;
    window.show();
    QSignalSpy loaded(&window, &MainWindow::Loaded);
    window.OpenPath(fixture_.capture_dir);
    QVERIFY(loaded.wait(30000));
    const fs::path session_file = Scratch("fill") / "session.json";
    window.review()->SetSessionFile(session_file);
    const TrackResult before = *window.result()->result;
    const int label = before.FindLabel("LKNE");
    const int first = 60;
    const int last = 66;
    for (int f = first - 1; f <= last + 1; ++f) {
      QVERIFY(before.At(f, label).source != MarkerSource::kMissing);
    }
    QSignalSpy applied(&window, &MainWindow::EditApplied);
    window.RequestEdit({EditKind::kUnlabel, "LKNE", "", first, last});
    QVERIFY(applied.wait(10000));
    QCOMPARE(window.result()->result->At(63, label).source, MarkerSource::kMissing);
    window.FillGapFromSkeleton(label, 63);
    QVERIFY(applied.wait(10000));
    const TrackResult& filled = *window.result()->result;
    for (int f = first; f <= last; ++f) {
      QCOMPARE(filled.At(f, label).source, MarkerSource::kEdited);
      // The model's placement on the fitted posture is close to the measured
      // marker that was removed.
      const double error =
          (filled.At(f, label).position_mm - before.At(f, label).position_mm).norm();
      QVERIFY2(error < 25.0,
               qPrintable(QStringLiteral("frame %1: %2 mm").arg(f).arg(error)));
    }
    // The session records the model, so reopening it finds the skeleton.
    QCOMPARE(fs::canonical(LoadSession(session_file).model),
             fs::canonical(fixture_.model_path));
    const auto log = window.review()->session().edits;
    QCOMPARE(log.size(), size_t{2});
    QVERIFY(log.back().kind == EditKind::kFillPredicted);
    // Re-run over the gap (the skeleton fitted to the other markers), not
    // the run's postures, and the log says so.
    QCOMPARE(log.back().note, std::string("skeleton prediction re-run over the gap"));
    const auto from_postures = PredictLabel(*window.skeleton(), label, first, last);
    QVERIFY(from_postures[3].has_value());
    QVERIFY((*from_postures[3] - filled.At(first + 3, label).position_mm).norm() > 1e-6);
    // The log replays without the model.
    const TrackResult replayed = ReplayEdits(before, log);
    QCOMPARE(replayed.At(63, label).position_mm, filled.At(63, label).position_mm);
    window.undo_stack()->undo();
    QCOMPARE(window.result()->result->At(63, label).source, MarkerSource::kMissing);
    // A present marker is refused.
    QSignalSpy failed(&window, &MainWindow::EditFailed);
    window.FillGapFromSkeleton(label, 10);
    QCOMPARE(failed.size(), 1);
  }

  void ExportWritesReadableFiles() {
    MainWindow window;
    window.show();
    QSignalSpy loaded(&window, &MainWindow::Loaded);
    window.OpenPath(fixture_.capture_dir);
    QVERIFY(loaded.wait(30000));
    const TrackResult& track = *window.result()->result;
    const fs::path dir = Scratch("export");
    QSignalSpy exported(&window, &MainWindow::Exported);
    for (const char* name :
         {"labelled.c3d", "labelled.trc", "skeleton.bvh", "markers.csv"}) {
      window.ExportTo(dir / name);
      QVERIFY(exported.wait(20000));
      QVERIFY2(exported.back().at(1).toString().isEmpty(),
               qPrintable(exported.back().at(1).toString()));
    }
    for (const char* name : {"labelled.c3d", "labelled.trc"}) {
      const MarkerTrajectories back = ReadTrajectories(dir / name);
      QCOMPARE(back.num_frames, track.num_frames);
      QCOMPARE(back.NumMarkers(), track.NumLabels());
      const int l = track.FindLabel("LKNE");
      const int m =
          static_cast<int>(std::find(back.labels.begin(), back.labels.end(), "LKNE") -
                           back.labels.begin());
      QVERIFY(m < back.NumMarkers());
      QVERIFY((back.Position(40, m) - track.At(40, l).position_mm).norm() < 0.5);
    }
    const TrackResult csv = ReadMarkersCsv(dir / "markers.csv");
    QCOMPARE(csv.num_frames, track.num_frames);
    QCOMPARE(csv.At(40, 3).source, track.At(40, 3).source);
    const BvhMotion bvh = ReadBvh(dir / "skeleton.bvh");
    QCOMPARE(bvh.NumFrames(), track.num_frames);
    QVERIFY(bvh.Find("l_knee") >= 0);
    // The exported motion puts the knee where the fitted skeleton has it.
    const int frame = track.num_frames / 2;
    const std::vector<Eigen::Vector3d> nodes = BvhNodePositions(bvh, frame);
    const int knee = DefaultSkeleton().FindJoint("l_knee");
    QVERIFY((nodes[bvh.Find("l_knee")] -
             window.skeleton()->poses[frame]->joint_in_world_mm[knee])
                .norm() < 1.0);
  }

  void RunDialogTracksWithTheModel() {
    auto capture = LoadCaptureSnapshot(fixture_.capture_dir);
    TrackRunDialog dialog(capture, RunKind::kTrackModel);
    QCOMPARE(dialog.request().model.filename().string(), std::string("MODEL.json"));
    dialog.request().model = fixture_.model_path;
    dialog.request().output_dir = Scratch("track_model");
    // The form carries the skeleton tracker's registry.
    QVERIFY(dialog.findChild<QWidget*>(
        QString::fromStdString(SkeletonTrackerOptions::Registry().fields[0].name)));
    dialog.show();
    QSignalSpy done(&dialog, &TrackRunDialog::Done);
    QSignalSpy finished(&dialog, &TrackRunDialog::Finished);
    dialog.Start();
    QVERIFY(done.wait(60000));
    QCOMPARE(done.front().front().toBool(), true);
    QCOMPARE(finished.size(), 1);
    const auto& outcome = dialog.outcome();
    QVERIFY(outcome.result);
    QCOMPARE(outcome.result->result->num_frames, capture->capture.NumFrames());
    QVERIFY(fs::is_regular_file(dialog.request().output_dir / "skeleton.bvh"));
    std::string note;
    const auto skeleton = LoadSkeletonMotion(*outcome.result, capture->dir, {}, &note);
    QVERIFY(skeleton && skeleton->model);
    // The simulated capture's truth scored the stereo matches (Fig. 8) and
    // the static-reflection mask in report.json.
    const nlohmann::json report = nlohmann::json::parse(
        ReadFileToString(dialog.request().output_dir / "report.json"));
    QVERIFY(report["skeleton"].contains("stereo_matches"));
    QCOMPARE(report["skeleton"]["static_reflections"]["marker_images_held"].get<int>(),
             0);
  }

  void RunDialogCalibratesAndCancels() {
    const fs::path dir = Scratch("calibrate");
    const fs::path capture_dir = WriteCalibrationCapture(dir / "calibration", 500);
    auto capture = LoadCaptureSnapshot(capture_dir);
    {
      // Cancelled while tracking: no model.
      TrackRunDialog dialog(capture, RunKind::kCalibrate);
      dialog.request().output_dir = dir / "cancelled";
      QSignalSpy done(&dialog, &TrackRunDialog::Done);
      dialog.Start();
      dialog.Cancel();
      QVERIFY(done.wait(60000));
      QVERIFY(dialog.outcome().stopped);
      QVERIFY(dialog.outcome().model_path.empty());
      QVERIFY(!fs::exists(dir / "cancelled" / "MODEL.json"));
    }
    {
      // Cancelled while calibrating (core Calibrate's stop flag): no model.
      TrackRunDialog dialog(capture, RunKind::kCalibrate);
      dialog.request().output_dir = dir / "cancelled_calibration";
      QStringList phases;
      connect(&dialog, &TrackRunDialog::PhaseChanged, &dialog,
              [&dialog, &phases](const QString& phase) {
                phases << phase;
                if (phase == QStringLiteral("calibrating: per-frame fit"))
                  dialog.Cancel();
              });
      QSignalSpy done(&dialog, &TrackRunDialog::Done);
      dialog.Start();
      QVERIFY(done.wait(120000));
      QVERIFY2(phases.contains(QStringLiteral("calibrating: per-frame fit")),
               qPrintable(phases.join(QStringLiteral(", "))));
      QVERIFY(dialog.outcome().stopped);
      QVERIFY(dialog.outcome().model_path.empty());
      QVERIFY(
          fs::is_regular_file(dir / "cancelled_calibration" / "track" / "markers.csv"));
      QVERIFY(!fs::exists(dir / "cancelled_calibration" / "MODEL.json"));
    }
    TrackRunDialog dialog(capture, RunKind::kCalibrate);
    dialog.request().output_dir = dir / "out";
    dialog.request().calibrate.motion_stride = 10;
    dialog.request().calibrate.calibration.max_fit_frames = 40;
    QVERIFY(dialog.findChild<QWidget*>(QStringLiteral("fit-frames")));
    dialog.show();
    QSignalSpy done(&dialog, &TrackRunDialog::Done);
    QSignalSpy calibrated(&dialog, &TrackRunDialog::Calibrated);
    dialog.Start();
    QVERIFY(done.wait(240000));
    QVERIFY2(done.front().front().toBool(), qPrintable(dialog.outcome().error));
    QCOMPARE(calibrated.size(), 1);
    const fs::path model_path = calibrated.front().front().toString().toStdString();
    QCOMPARE(model_path, dir / "out" / "MODEL.json");
    const CalibrationModel model = LoadModel(model_path);
    QCOMPARE(static_cast<int>(model.bone_lengths_mm.size()),
             DefaultSkeleton().NumBones());
    QVERIFY(model.marker_model.NumMarkers() >= 30);
    QVERIFY(fs::is_regular_file(dir / "out" / "report" / "skeleton.bvh"));
    QVERIFY(fs::is_regular_file(dir / "out" / "track" / "markers.csv"));

    // The inspection of that model: the skeleton over the calibration motion.
    CalibrationDialog inspection(model_path);
    inspection.show();
    QSignalSpy ready(&inspection, &CalibrationDialog::Ready);
    QVERIFY(ready.wait(30000));
    QVERIFY(ready.front().front().toBool());
    QVERIFY(inspection.motion().trajectories);
    QCOMPARE(inspection.motion().trajectories->num_frames, 500);
    QCOMPARE(inspection.ShowMotionFrame(250), 250);
    QCOMPARE(inspection.scene_view()->DrawnBoneCount(), DefaultSkeleton().NumBones());
    QVERIFY(inspection.scene_view()->DrawnMarkerCount() >= 30);
    // Re-run a joint with the options calibration used: the same estimate.
    const auto knee =
        std::find_if(model.joints.begin(), model.joints.end(),
                     [](const JointStatistics& j) { return j.joint == "l_knee"; });
    QVERIFY(knee != model.joints.end());
    QSignalSpy rerun(&inspection, &CalibrationDialog::JointRerun);
    inspection.RerunJoint("l_knee");
    QVERIFY(rerun.wait(60000));
    QVERIFY(rerun.front().at(1).toBool());
    const JointReview& review =
        *std::find_if(inspection.review().begin(), inspection.review().end(),
                      [](const JointReview& r) { return r.joint == "l_knee"; });
    QVERIFY(review.rerun.has_value());
    QCOMPARE(QString::fromStdString(ToString(review.rerun->method)),
             QString::fromStdString(knee->method));
    QVERIFY(std::abs(review.rerun->residual_mm - knee->residual_mm) < 0.05);
    QVERIFY(std::abs(review.rerun->coverage_deg - knee->coverage_deg) < 0.5);
    // A stricter coverage bar turns a weakly covered joint to its fallback.
    inspection.joint_options().min_coverage_deg = knee->coverage_deg + 10.0;
    inspection.RerunJoint("l_knee");
    QVERIFY(rerun.wait(60000));
    QVERIFY(review.rerun->method != JointCentreMethod::kSphereFit ||
            review.rerun->coverage_deg >= knee->coverage_deg + 10.0);
    inspection.AcceptJoint("l_knee");
    QVERIFY(review.accepted);
    const nlohmann::json saved =
        nlohmann::json::parse(ReadFileToString(inspection.ReviewFile()));
    bool found = false;
    for (const auto& j : saved["joints"]) {
      if (j["joint"] == "l_knee") {
        found = true;
        QVERIFY(j["accepted"].get<bool>());
        QVERIFY(j.contains("rerun"));
      }
    }
    QVERIFY(found);

    // Rebuild with the verdicts (core Calibrate with the joint reviews).
    const std::string before_text = ReadFileToString(model_path);
    inspection.rebuild_options().max_fit_frames = 40;
    QSignalSpy rebuilt(&inspection, &CalibrationDialog::Rebuilt);
    // A cancelled rebuild writes nothing.
    inspection.RebuildModel();
    QVERIFY(inspection.rebuilding());
    inspection.CancelRebuild();
    QVERIFY(rebuilt.wait(60000));
    QVERIFY(!rebuilt.back().front().toBool());
    QVERIFY(inspection.last_rebuild().stopped);
    QCOMPARE(ReadFileToString(model_path), before_text);
    QVERIFY(!fs::exists(inspection.BackupFile()));
    // The knee re-run with the stricter bar, the right elbow rejected.
    QVERIFY(review.rerun->method != JointCentreMethod::kSphereFit);
    inspection.RejectJoint("r_elbow");
    inspection.RebuildModel();
    QVERIFY(rebuilt.wait(240000));
    QVERIFY2(rebuilt.back().front().toBool(),
             qPrintable(inspection.last_rebuild().error));
    const CalibrationModel after = LoadModel(model_path);
    auto joint_of = [](const CalibrationModel& m, const char* name) {
      return *std::find_if(m.joints.begin(), m.joints.end(),
                           [name](const JointStatistics& j) { return j.joint == name; });
    };
    QCOMPARE(joint_of(after, "l_knee").review, std::string("rerun"));
    QCOMPARE(joint_of(after, "l_knee").method, ToString(review.rerun->method));
    QVERIFY(joint_of(after, "l_knee").method != knee->method);
    QCOMPARE(joint_of(after, "r_elbow").review, std::string("rejected"));
    QCOMPARE(joint_of(after, "r_elbow").method, std::string("marker_midpoint"));
    QCOMPARE(joint_of(after, "l_hip").review, std::string());
    // The thigh's initial length follows the knee's new centre.
    const int thigh = DefaultSkeleton().joint(DefaultSkeleton().FindJoint("l_knee")).bone;
    QVERIFY(std::abs(after.bones[thigh].initial_mm - model.bones[thigh].initial_mm) >
            0.5);
    // The previous model is kept, as it was; the report follows the new one.
    QCOMPARE(ReadFileToString(inspection.BackupFile()), before_text);
    const nlohmann::json report =
        nlohmann::json::parse(ReadFileToString(dir / "out" / "report" / "report.json"));
    QCOMPARE(report["rebuilt_with_reviews"]["r_elbow"].get<std::string>(),
             std::string("rejected"));
    // The inspection shows the new model, the verdicts restored from the file.
    QCOMPARE(joint_of(*inspection.model(), "l_knee").method,
             joint_of(after, "l_knee").method);
    const auto restored =
        std::find_if(inspection.review().begin(), inspection.review().end(),
                     [](const JointReview& r) { return r.joint == "l_knee"; });
    QVERIFY(restored->rerun_options.has_value());
    QCOMPARE(restored->rerun_options->min_coverage_deg, knee->coverage_deg + 10.0);
    QCOMPARE(inspection.ShowMotionFrame(250), 250);
    QCOMPARE(inspection.scene_view()->DrawnBoneCount(), DefaultSkeleton().NumBones());
  }

 private:
  SkeletonFixture fixture_;
};

}  // namespace skeltrack::ui

int main(int argc, char** argv) {
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication app(argc, argv);
  skeltrack::ui::SkeletonViewTest test;
  return QTest::qExec(&test, argc, argv);
}
#include "skeleton_view_test.moc"
