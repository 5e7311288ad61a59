// QtTest: first-frame label assignment (auto-advance, re-assignment, skip,
// marker set built in the dialog), the dialog on a synthetic capture writing
// a seed.csv that matches the truth, and binocular-match confirmation.
#include <QVTKOpenGLNativeWidget.h>

#include <QtTest/QtTest>
#include <filesystem>

#include "core/io/markerset.h"
#include "core/io/truth.h"
#include "ui/binocular_dialog.h"
#include "ui/labelling_dialog.h"
#include "ui/labelling_model.h"
#include "ui/studio_fixture.h"

namespace skeltrack::ui {

namespace fs = std::filesystem;

namespace {

FramePoints ThreePoints() {
  FramePoints points;
  for (int i = 0; i < 3; ++i) {
    ReconstructedPoint p;
    p.position_in_world_mm = Eigen::Vector3d(100.0 * i, 0.0, 1000.0);
    points.points.push_back(p);
  }
  return points;
}

MarkerSet ThreeMarkers() {
  MarkerSet set;
  set.markers = {
      {"LSHO", "l_shoulder", ""}, {"LELB", "l_elbow", ""}, {"LWRA", "l_wrist", ""}};
  return set;
}

}  // namespace

class LabellingDialogTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() {
    fixture_ =
        WriteStudioFixture(fs::path(SKELTRACK_TEST_TMP_DIR) / "labelling_dialog_test");
  }

  void AutoAdvanceAndReassignment() {
    LabellingModel model(ThreePoints(), ThreeMarkers());
    QCOMPARE(model.current_label(), 0);
    QVERIFY(model.AssignCurrent(2));  // LSHO -> point 2
    QCOMPARE(model.current_label(), 1);
    QVERIFY(model.AssignCurrent(0));  // LELB -> point 0
    QCOMPARE(model.current_label(), 2);
    // Giving LWRA the point LSHO had frees LSHO, which becomes current next.
    QVERIFY(model.AssignCurrent(2));
    QCOMPARE(model.PointOfLabel(0), -1);
    QCOMPARE(model.LabelOfPoint(2), 2);
    QCOMPARE(model.current_label(), 0);
    model.Skip();  // LSHO stays unlabelled; the only unlabelled label is itself
    QCOMPARE(model.current_label(), 1);
    model.SetCurrentLabel(0);
    QVERIFY(model.AssignCurrent(1));
    QCOMPARE(model.NumAssigned(), 3);
    QCOMPARE(model.NextUnlabelled(0), -1);
    const std::vector<SeedMarker> seed = model.Seed();
    QCOMPARE(seed.size(), size_t{3});
    QCOMPARE(QString::fromStdString(seed[0].label), QStringLiteral("LSHO"));
    QCOMPARE(seed[0].position_mm.x(), 100.0);
    QCOMPARE(seed[2].position_mm.x(), 200.0);
    // A rejected point takes no label and loses the one it had.
    model.RejectPoint(1);
    QCOMPARE(model.PointOfLabel(0), -1);
    QVERIFY(!model.Assign(0, 1));
  }

  void MarkerSetBuiltInTheDialog() {
    LabellingModel model(ThreePoints(), MarkerSet{});
    QCOMPARE(model.current_label(), -1);
    QVERIFY(!model.AssignCurrent(0));
    QVERIFY(model.AddMarker({"RKNE", "r_knee", ""}));
    QVERIFY(!model.AddMarker({"RKNE", "r_knee", ""}));  // duplicate
    QVERIFY(!model.AddMarker({"", "r_knee", ""}));
    QVERIFY(model.AddMarker({"RANK", "r_ankle", ""}));
    QCOMPARE(model.current_label(), 0);
    QVERIFY(model.AssignCurrent(1));
    QVERIFY(model.AssignCurrent(0));
    model.RemoveMarker(0);
    QCOMPARE(model.NumLabels(), 1);
    QCOMPARE(model.LabelOfPoint(0), 0);
    QCOMPARE(model.LabelOfPoint(1), -1);
    // Swapping in a marker set keeps assignments by label name.
    model.SetMarkerSet(ThreeMarkers());
    QCOMPARE(model.NumAssigned(), 0);
    MarkerSet with_rank = ThreeMarkers();
    with_rank.markers.push_back({"RANK", "r_ankle", ""});
    model.AddMarker({"RANK", "r_ankle", ""});
    model.Assign(3, 0);
    model.SetMarkerSet(with_rank);
    QCOMPARE(model.PointOfLabel(3), 0);
  }

  void DialogLabelsTheFirstFrameAndWritesTheSeed() {
    auto capture = LoadCaptureSnapshot(fixture_.capture_dir);
    QVERIFY(capture->marker_set);
    QVERIFY(capture->truth);
    LabellingDialog dialog(capture, capture->marker_set);
    dialog.show();
    QSignalSpy ready(&dialog, &LabellingDialog::Ready);
    QVERIFY(ready.wait(20000));
    LabellingModel* model = dialog.model();
    QVERIFY(model != nullptr);
    QVERIFY2(model->NumPoints() >= 12, qPrintable(QString::number(model->NumPoints())));
    const MarkerTrajectories& truth = *capture->truth;
    int placed = 0;
    for (int step = 0; step < model->NumLabels(); ++step) {
      const int label = model->current_label();
      const int m = truth.Find(model->marker_set().markers[label].label);
      QVERIFY(m >= 0);
      int best = -1;
      double best_mm = 15.0;
      for (int p = 0; p < model->NumPoints(); ++p) {
        const double d =
            (model->points().points[p].position_in_world_mm - truth.Position(0, m))
                .norm();
        if (d < best_mm) {
          best_mm = d;
          best = p;
        }
      }
      if (best < 0) {
        model->Skip();  // this marker was not reconstructed in frame 0
        continue;
      }
      dialog.PickPoint(best);
      ++placed;
      // Auto-advance: the next label in order is current now.
      if (model->NumAssigned() < model->NumLabels() && step + 1 < model->NumLabels()) {
        QCOMPARE(model->current_label(), model->NextUnlabelled(label));
      }
    }
    QVERIFY(placed >= 12);
    const fs::path seed_path =
        fs::path(SKELTRACK_TEST_TMP_DIR) / "labelling_dialog_test" / "seed.csv";
    QSignalSpy written(&dialog, &LabellingDialog::SeedWritten);
    QCOMPARE(dialog.WriteSeedFile(seed_path), QString());
    QCOMPARE(written.size(), 1);
    const std::vector<SeedMarker> seed = LoadSeed(seed_path);
    QCOMPARE(static_cast<int>(seed.size()), placed);
    for (const SeedMarker& s : seed) {
      const int m = truth.Find(s.label);
      QVERIFY((s.position_mm - truth.Position(0, m)).norm() < 3.0);
    }
  }

  void BinocularConfirmation() {
    auto capture = LoadCaptureSnapshot(fixture_.capture_dir);
    FramePoints points = ReconstructFramePoints(capture->capture, 0);
    QVERIFY(!points.points.empty());
    // Make the first point binocular: keep two of its centroids.
    ReconstructedPoint& p = points.points.front();
    QVERIFY(p.NumCameras() >= 3);
    p.centroids.resize(2);
    p.origin = PointOrigin::kBinocular;
    const Eigen::Vector3d before = p.position_in_world_mm;
    LabellingModel model(std::move(points), *capture->marker_set);
    BinocularDialog dialog(capture, &model);
    dialog.show();
    QVERIFY(std::find(dialog.points().begin(), dialog.points().end(), 0) !=
            dialog.points().end());
    QCOMPARE(dialog.current(), 0);
    QVERIFY(!dialog.candidates().empty());
    QCOMPARE(dialog.candidates().front(), model.points().points[0].centroids[1].index);
    if (dialog.candidates().size() > 1) {
      // Another candidate on the band re-triangulates the point elsewhere.
      QVERIFY(dialog.OtherCandidate());
      QVERIFY((model.points().points[0].position_in_world_mm - before).norm() > 1.0);
    }
    dialog.Reject();
    QVERIFY(model.Rejected(0));
    QVERIFY(!model.Assign(0, 0));
  }

 private:
  StudioFixture fixture_;
};

}  // namespace skeltrack::ui

int main(int argc, char** argv) {
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication app(argc, argv);
  skeltrack::ui::LabellingDialogTest test;
  return QTest::qExec(&test, argc, argv);
}
#include "labelling_dialog_test.moc"
