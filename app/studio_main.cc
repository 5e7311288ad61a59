// skeltrack-studio: the Qt + VTK desktop application for labelling, review
// and calibration inspection.
//   skeltrack-studio [CAPTURE_DIR | SESSION] [--result OUT] [--demo]
//                    [--frame N] [--select LABEL] [--screenshot FILE.png]
// --demo opens build/demo/karate (found beside the binary: ../demo/karate,
// or ../share/skeltrack/demo/karate once installed, or $SKELTRACK_DEMO_DIR)
// with the result the build made (tracked with the calibrated skeleton model,
// drawn in 3-D), tracking it once in the background when it has no result yet.
#include <QVTKOpenGLNativeWidget.h>
#include <glog/logging.h>

#include <QApplication>
#include <QCommandLineParser>
#include <QDialog>
#include <QDir>
#include <QPointer>
#include <QSurfaceFormat>
#include <QTimer>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "app/version.h"
#include "ui/main_window.h"
#include "ui/studio_paths.h"

int main(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  FLAGS_logtostderr = true;
  FLAGS_minloglevel = 1;
  // VTK's Qt widget needs its surface format before the application exists.
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication app(argc, argv);
  QApplication::setApplicationName(QStringLiteral("skeltrack-studio"));
  QApplication::setApplicationVersion(QString::fromLatin1(skeltrack::kVersion));
  QApplication::setOrganizationName(QStringLiteral("skeltrack"));

  QCommandLineParser parser;
  parser.setApplicationDescription(QStringLiteral(
      "skeltrack studio: label first frames, review flagged frames and inspect "
      "calibrations of optical motion captures."));
  parser.addHelpOption();
  parser.addVersionOption();
  parser.addPositionalArgument(QStringLiteral("path"),
                               QStringLiteral("A capture directory or a session file."),
                               QStringLiteral("[CAPTURE_DIR | SESSION]"));
  const QCommandLineOption demo_option(
      QStringLiteral("demo"), QStringLiteral("Open the bundled demo capture (karate)."));
  const QCommandLineOption result_option(
      QStringLiteral("result"),
      QStringLiteral("Track output (markers.csv, report.json)."), QStringLiteral("OUT"));
  const QCommandLineOption frame_option(QStringLiteral("frame"),
                                        QStringLiteral("Frame to show first."),
                                        QStringLiteral("N"), QStringLiteral("0"));
  const QCommandLineOption select_option(QStringLiteral("select"),
                                         QStringLiteral("Label to select first."),
                                         QStringLiteral("LABEL"));
  const QCommandLineOption screenshot_option(
      QStringLiteral("screenshot"),
      QStringLiteral("Write a picture of the main window after loading, then exit."),
      QStringLiteral("FILE.png"));
  const QCommandLineOption dialog_option(
      QStringLiteral("dialog"),
      QStringLiteral(
          "Open a dialog after loading: labelling, track, track-model, "
          "calibrate, plots, calibration:MODEL.json, calibration-joints:MODEL.json or "
          "calibration-3d:MODEL.json "
          "(--screenshot then pictures it)."),
      QStringLiteral("NAME"));
  parser.addOptions({demo_option, result_option, frame_option, select_option,
                     screenshot_option, dialog_option});
  parser.process(app);

  std::filesystem::path path;
  if (parser.isSet(demo_option)) {
    const std::filesystem::path demo = skeltrack::ui::DemoCaptureDir("karate");
    if (demo.empty()) {
      std::cerr << "skeltrack-studio: the bundled demo was not found (looked in "
                << skeltrack::ui::DemoSearchPathsText() << ")\n";
      return 1;
    }
    path = demo;
  } else if (!parser.positionalArguments().isEmpty()) {
    path = parser.positionalArguments().front().toStdString();
  }

  skeltrack::ui::MainWindow window;
  const QString screenshot = parser.value(screenshot_option);
  const int first_frame = parser.value(frame_option).toInt();
  const QString select = parser.value(select_option);
  int exit_code = 0;

  // After loading (and, for a demo never tracked before, a first track run):
  // go to the requested frame and label, and take the screenshot if asked.
  auto show_first = [&] {
    window.SetFrame(first_frame);
    if (!select.isEmpty() && window.result()) {
      window.SelectLabel(window.result()->result->FindLabel(select.toStdString()));
    }
    window.RedrawNow();
    QPointer<QDialog> dialog;
    if (parser.isSet(dialog_option)) {
      dialog = window.OpenNamedDialog(parser.value(dialog_option));
      if (!dialog) std::cerr << "skeltrack-studio: cannot open that dialog now\n";
    }
    if (screenshot.isEmpty()) return;
    // Let the layout settle, workers finish and VTK render before grabbing.
    QTimer::singleShot(dialog ? 2500 : 700, &window, [&, dialog] {
      window.RedrawNow();
      const QPixmap picture = dialog ? dialog->grab() : window.grab();
      if (picture.isNull() || !picture.save(screenshot)) {
        std::cerr << "skeltrack-studio: could not write " << screenshot.toStdString()
                  << "\n";
        exit_code = 1;
      }
      QApplication::exit(exit_code);
    });
  };
  const bool demo = parser.isSet(demo_option);
  QObject::connect(&window, &skeltrack::ui::MainWindow::TrackFinished, &window,
                   [&](bool) { show_first(); });
  QObject::connect(&window, &skeltrack::ui::MainWindow::Loaded, &window, [&] {
    if (demo && !window.result()) {
      // The bundled demo opens tracked: the engine runs once, in the
      // background, and writes demo/karate/out for the next start.
      window.TrackInBackground();
      return;
    }
    show_first();
  });
  QObject::connect(&window, &skeltrack::ui::MainWindow::LoadFailed, &window,
                   [&](const QString& message) {
                     std::cerr << "skeltrack-studio: " << message.toStdString() << "\n";
                     if (!screenshot.isEmpty()) QApplication::exit(1);
                   });

  window.show();
  if (!path.empty()) {
    window.OpenPath(path, parser.value(result_option).toStdString());
  } else if (!screenshot.isEmpty()) {
    QTimer::singleShot(500, &window, [&] {
      if (!window.grab().save(screenshot)) exit_code = 1;
      QApplication::exit(exit_code);
    });
  }
  const int code = app.exec();
  return code != 0 ? code : exit_code;
}
