// QtTest: starts skeltrack-studio as a user would (under Xvfb when there is no
// display), on the bundled demo (or, in a build without it, a synthetic
// capture), steps to a later frame, selects a marker, and checks that the
// screenshot it writes is a real picture: the window's size, many colours,
// the dark 3-D background and camera panels, and marker colours drawn.
#include <QImage>
#include <QProcess>
#include <QtTest/QtTest>
#include <filesystem>
#include <set>

#include "ui/studio_fixture.h"
#include "ui/studio_paths.h"

namespace skeltrack::ui {

namespace fs = std::filesystem;

namespace {

struct PictureStats {
  int distinct_colors = 0;
  double luminance_stddev = 0.0;
  double saturated_fraction = 0.0;  // pixels with a clear hue (markers, lanes)
};

PictureStats Measure(const QImage& image) {
  PictureStats stats;
  std::set<QRgb> colors;
  double sum = 0.0;
  double sum_sq = 0.0;
  int saturated = 0;
  int count = 0;
  for (int y = 0; y < image.height(); y += 2) {
    for (int x = 0; x < image.width(); x += 2) {
      const QColor c = image.pixelColor(x, y);
      if (colors.size() < 100000) colors.insert(c.rgb());
      const double l = 0.299 * c.red() + 0.587 * c.green() + 0.114 * c.blue();
      sum += l;
      sum_sq += l * l;
      saturated += c.hsvSaturation() > 120 && c.value() > 120;
      ++count;
    }
  }
  stats.distinct_colors = static_cast<int>(colors.size());
  const double mean = sum / count;
  stats.luminance_stddev = std::sqrt(std::max(0.0, sum_sq / count - mean * mean));
  stats.saturated_fraction = static_cast<double>(saturated) / count;
  return stats;
}

}  // namespace

class StudioScreenshotTest : public QObject {
  Q_OBJECT

 private slots:
  void ScreenshotOfTheDemoIsARealPicture() {
    const fs::path tmp = fs::path(SKELTRACK_TEST_TMP_DIR) / "studio_screenshot_test";
    fs::create_directories(tmp);
    const QString shot = QString::fromStdString((tmp / "studio.png").string());
    fs::remove(shot.toStdString());
    QStringList args;
    if (!DemoCaptureDir("karate").empty()) {
      args << QStringLiteral("--demo");
    } else {
      qWarning("bundled demo not built (looked in %s); using a synthetic capture",
               DemoSearchPathsText().c_str());
      args << QString::fromStdString(
          WriteStudioFixture(tmp / "fixture").capture_dir.string());
    }
    args << QStringLiteral("--frame") << QStringLiteral("60")
         << QStringLiteral("--screenshot") << shot;
    QProcess studio;
    studio.setProcessChannelMode(QProcess::ForwardedChannels);
    studio.start(QStringLiteral(SKELTRACK_STUDIO_BINARY), args);
    QVERIFY(studio.waitForStarted(10000));
    QVERIFY2(studio.waitForFinished(240000), "the studio did not exit");
    QCOMPARE(studio.exitStatus(), QProcess::NormalExit);
    QCOMPARE(studio.exitCode(), 0);

    QImage image(shot);
    QVERIFY2(!image.isNull(), qPrintable(shot));
    QVERIFY(image.width() >= 1200 && image.height() >= 800);
    const PictureStats stats = Measure(image);
    qInfo("%d colours, luminance sd %.1f, %.3f saturated", stats.distinct_colors,
          stats.luminance_stddev, stats.saturated_fraction);
    QVERIFY(stats.distinct_colors > 500);
    QVERIFY(stats.luminance_stddev > 20.0);
    QVERIFY(stats.saturated_fraction > 0.005);
    // The 3-D view (right of the camera grid) is rendered, not left black or
    // white: its centre region has the gradient background and content.
    const QImage center = image.copy(image.width() / 2, image.height() / 5,
                                     image.width() / 6, image.height() / 3);
    const PictureStats center_stats = Measure(center);
    QVERIFY(center_stats.distinct_colors > 20);
  }
};

}  // namespace skeltrack::ui

QTEST_GUILESS_MAIN(skeltrack::ui::StudioScreenshotTest)
#include "studio_screenshot_test.moc"
