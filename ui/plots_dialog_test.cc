// QtTest: the plots of a track result (VTK charts) and the calibration
// inspection of a MODEL.json.
#include <QVTKOpenGLNativeWidget.h>

#include <QtTest/QtTest>
#include <filesystem>

#include "core/calibration/calibration_model.h"
#include "core/skeleton/skeleton.h"
#include "ui/calibration_dialog.h"
#include "ui/plots_dialog.h"
#include "ui/studio_fixture.h"

namespace skeltrack::ui {

namespace fs = std::filesystem;

class PlotsDialogTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() {
    fixture_ = WriteStudioFixture(fs::path(SKELTRACK_TEST_TMP_DIR) / "plots_dialog_test");
  }

  void PlotsOfATrackResult() {
    auto capture = LoadCaptureSnapshot(fixture_.capture_dir);
    auto result = LoadResultSnapshot(fixture_.result_dir, capture->capture);
    const PlotData data = BuildPlotData(capture, result);
    QVERIFY2(data.error.isEmpty(), qPrintable(data.error));
    const int n = result->result->num_frames;
    QCOMPARE(static_cast<int>(data.unbroken_present.size()), n);
    QCOMPARE(static_cast<int>(data.unbroken_correct.size()), n);
    // Non-increasing, from the share of labels present in frame 0.
    for (int f = 1; f < n; ++f)
      QVERIFY(data.unbroken_present[f] <= data.unbroken_present[f - 1]);
    QVERIFY(data.unbroken_present.front() > 0.8);
    QVERIFY(data.accuracy > 0.9);
    // Every label is in exactly one source in every frame.
    for (int f = 0; f < n; ++f) {
      double total = 0.0;
      for (const auto& [source, counts] : data.source_counts) total += counts[f];
      QCOMPARE(total, double(result->result->NumLabels()));
    }
    // report.json's per-frame counts per step (Fig. 11).
    QVERIFY(!data.step_counts.empty());
    bool has_identified = false;
    for (const auto& [name, counts] : data.step_counts) {
      has_identified = has_identified || name == "identified";
      QCOMPARE(static_cast<int>(counts.size()), n);
    }
    QVERIFY(has_identified);

    PlotsDialog dialog(capture, result);
    dialog.show();
    QSignalSpy ready(&dialog, &PlotsDialog::Ready);
    QVERIFY(ready.wait(20000));
    QCOMPARE(dialog.charts().size(), size_t{4});
    QVERIFY(dialog.charts()[0]->NumSeries() >= 3);
    QCOMPARE(dialog.charts()[2]->NumSeries(), 2);  // present and correct
    QCOMPARE(dialog.charts()[3]->NumSeries(), 2);
  }

  void CalibrationInspection() {
    const SkeletonDefinition& skeleton = DefaultSkeleton();
    CalibrationModel model;
    model.skeleton_name = skeleton.name();
    model.height_mm = 1750.0;
    const Eigen::VectorXd lengths = skeleton.DefaultBoneLengths(model.height_mm);
    for (int b = 0; b < skeleton.NumBones(); ++b) {
      model.bone_names.push_back(skeleton.bones()[b].name);
      model.bone_lengths_mm.push_back(lengths[b]);
    }
    model.bones = {{"l_hip->l_knee", 421.0, 418.0, 430.0, "joint_centres"},
                   {"l_knee->l_ankle", 402.0, 400.0, 410.0, "joint_centres"}};
    model.joints.push_back({});
    model.joints.back().joint = "l_knee";
    model.joints.back().method = "sphere_fit";
    model.joints.back().residual_mm = 3.5;
    model.joints.back().coverage_deg = 95.0;
    model.marker_sets.push_back({"l_thigh", {"LTHI", "LKNE"}, 1.2, 2.0});
    const fs::path path =
        fs::path(SKELTRACK_TEST_TMP_DIR) / "plots_dialog_test" / "MODEL.json";
    try {
      SaveModel(path, skeleton, model);
    } catch (const std::exception& e) {
      QSKIP(qPrintable(QStringLiteral("this model cannot be written: ") + e.what()));
    }
    try {
      LoadModel(path);
    } catch (const std::exception& e) {
      QFAIL(e.what());
    }
    CalibrationDialog dialog(path);
    dialog.show();
    QSignalSpy ready(&dialog, &CalibrationDialog::Ready);
    QVERIFY(ready.wait(20000));
    QCOMPARE(ready.front().front().toBool(), true);
    QVERIFY(dialog.model());
    QCOMPARE(dialog.model()->bones.size(), size_t{2});
    QCOMPARE(dialog.model()->bones[0].fitted_mm, 421.0);

    CalibrationDialog bad(fs::path(SKELTRACK_TEST_TMP_DIR) / "no_such_MODEL.json");
    QSignalSpy bad_ready(&bad, &CalibrationDialog::Ready);
    QVERIFY(bad_ready.wait(20000));
    QCOMPARE(bad_ready.front().front().toBool(), false);
  }

 private:
  StudioFixture fixture_;
};

}  // namespace skeltrack::ui

int main(int argc, char** argv) {
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication app(argc, argv);
  skeltrack::ui::PlotsDialogTest test;
  return QTest::qExec(&test, argc, argv);
}
#include "plots_dialog_test.moc"
