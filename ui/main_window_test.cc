// QtTest: the main window on a synthetic capture with a track result: it
// loads in the background, steps frames, draws the result's markers,
// edits with undo/redo, and reopens its autosaved session with the edit
// replayed.
#include <QVTKOpenGLNativeWidget.h>
#include <QUndoStack>
#include <QtTest/QtTest>
#include <filesystem>

#include "core/pipeline/session.h"
#include "ui/camera_view.h"
#include "ui/main_window.h"
#include "ui/scene_view.h"
#include "ui/studio_fixture.h"

namespace skeltrack::ui {

namespace fs = std::filesystem;

// Xvfb has no window manager to activate windows; the studio's shortcuts
// (window context) need an active window, so make it so directly.
void ActivateForKeys(QWidget* window) {
  QVERIFY(QTest::qWaitForWindowExposed(window));
  QApplication::setActiveWindow(window);
  QCOMPARE(QApplication::activeWindow(), window);
}

class MainWindowTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() {
    fixture_ = WriteStudioFixture(fs::path(SKELTRACK_TEST_TMP_DIR) / "main_window_test");
  }

  void LoadsCaptureAndResult() {
    MainWindow window;
    window.show();
    QSignalSpy loaded(&window, &MainWindow::Loaded);
    window.OpenPath(fixture_.capture_dir);
    QVERIFY(loaded.wait(20000));
    QVERIFY(window.capture());
    QVERIFY(window.result());
    QCOMPARE(window.capture()->capture.NumCameras(), 6);
    QCOMPARE(window.camera_grid()->views().size(), size_t{6});
    QCOMPARE(window.result()->result->NumLabels(), 14);
    window.RedrawNow();
    // Every label tracked in frame 0 is drawn in 3-D.
    int present = 0;
    for (int l = 0; l < 14; ++l) {
      present += window.result()->result->At(0, l).source != MarkerSource::kMissing;
    }
    QVERIFY(present >= 12);
    QCOMPARE(window.scene_view()->DrawnMarkerCount(), present);
  }

  void FrameStepsRedrawAndFollowKeys() {
    MainWindow window;
    window.show();
    QSignalSpy loaded(&window, &MainWindow::Loaded);
    window.OpenPath(fixture_.capture_dir);
    QVERIFY(loaded.wait(20000));
    ActivateForKeys(&window);
    for (int i = 0; i < 40; ++i) {
      window.StepFrames(1);
      QVERIFY(window.RedrawNow() >= 0.0);
    }
    QCOMPARE(window.display_state().frame, 40);
    // How long a step takes is measured by tests/bench/studio_bench, not here.
    // Keyboard: right arrow steps, left steps back.
    QTest::keyClick(&window, Qt::Key_Right);
    QCOMPARE(window.display_state().frame, 41);
    QTest::keyClick(&window, Qt::Key_Left);
    QTest::keyClick(&window, Qt::Key_Left);
    QCOMPARE(window.display_state().frame, 39);
  }

  void EditUndoRedoAndSessionReplay() {
    const fs::path session_file =
        fs::path(SKELTRACK_TEST_TMP_DIR) / "main_window_test" / "review" / "session.json";
    {
      MainWindow window;
      window.show();
      QSignalSpy loaded(&window, &MainWindow::Loaded);
      window.OpenPath(fixture_.capture_dir);
      QVERIFY(loaded.wait(20000));
      ActivateForKeys(&window);
      window.review()->SetSessionFile(session_file);
      const auto before = window.result()->result;
      const Eigen::Vector3d m00 = before->At(60, 0).position_mm;
      const Eigen::Vector3d m01 = before->At(60, 1).position_mm;
      QVERIFY(before->At(60, 0).source != MarkerSource::kMissing);
      QVERIFY(before->At(60, 1).source != MarkerSource::kMissing);
      QSignalSpy applied(&window, &MainWindow::EditApplied);
      window.RequestEdit({EditKind::kSwap, "M00", "M01", 50, -1});
      QVERIFY(applied.wait(10000));
      QCOMPARE(window.result()->result->At(60, 0).position_mm, m01);
      QCOMPARE(window.result()->result->At(60, 1).position_mm, m00);
      QCOMPARE(window.undo_stack()->count(), 1);
      // ctrl+Z undoes, ctrl+shift+Z redoes.
      QTest::keyClick(&window, Qt::Key_Z, Qt::ControlModifier);
      QCOMPARE(window.result()->result->At(60, 0).position_mm, m00);
      QCOMPARE(LoadSession(session_file).edits.size(), size_t{0});
      QTest::keyClick(&window, Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);
      QCOMPARE(window.result()->result->At(60, 0).position_mm, m01);
      QCOMPARE(LoadSession(session_file).edits.size(), size_t{1});
    }
    // Reopen the session: the swap is replayed on the track output.
    MainWindow window;
    window.show();
    QSignalSpy loaded(&window, &MainWindow::Loaded);
    window.OpenPath(session_file);
    QVERIFY(loaded.wait(20000));
    const TrackResult original = ReadMarkersCsv(fixture_.result_dir / "markers.csv");
    QCOMPARE(window.result()->result->At(60, 0).position_mm,
             original.At(60, 1).position_mm);
    QCOMPARE(window.result()->result->At(60, 0).source, MarkerSource::kEdited);
    QCOMPARE(window.review()->session().edits.size(), size_t{1});
  }

  void BadPathReportsAnError() {
    MainWindow window;
    QSignalSpy failed(&window, &MainWindow::LoadFailed);
    window.OpenPath(fs::path(SKELTRACK_TEST_TMP_DIR) / "no_such_capture");
    QVERIFY(failed.wait(5000));
    QVERIFY(
        failed.front().front().toString().contains(QStringLiteral("no_such_capture")));
  }

 private:
  StudioFixture fixture_;
};

}  // namespace skeltrack::ui

int main(int argc, char** argv) {
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication app(argc, argv);
  skeltrack::ui::MainWindowTest test;
  return QTest::qExec(&test, argc, argv);
}
#include "main_window_test.moc"
