#include "ui/colors.h"

#include <cmath>

namespace skeltrack::ui {

QColor LabelColor(int label_index) {
  constexpr double kGoldenAngleDeg = 137.50776405;
  const double hue = std::fmod(30.0 + label_index * kGoldenAngleDeg, 360.0);
  // Alternate lightness a little so that labels with close hues still differ.
  const int value = (label_index % 3 == 2) ? 200 : 245;
  const int saturation = (label_index % 2 == 0) ? 200 : 150;
  return QColor::fromHsv(static_cast<int>(hue), saturation, value);
}

QColor SourceColor(MarkerSource source) {
  switch (source) {
    case MarkerSource::kTrinocular:
      return QColor(46, 204, 64);
    case MarkerSource::kBinocular:
      return QColor(170, 230, 60);
    case MarkerSource::kTracked:
      return QColor(52, 152, 219);
    case MarkerSource::kMonocular:
      return QColor(0, 206, 209);
    case MarkerSource::kClosestLimb:
      return QColor(155, 89, 182);
    case MarkerSource::kBound:
      return QColor(255, 133, 27);
    case MarkerSource::kPredicted:
      return QColor(231, 76, 60);
    case MarkerSource::kEdited:
      return QColor(240, 240, 240);
    case MarkerSource::kMissing:
      return QColor(45, 45, 50);
  }
  return QColor(45, 45, 50);
}

QColor UnusedCentroidColor() { return QColor(150, 150, 150); }
QColor GhostCentroidColor() { return QColor(255, 0, 200); }
QColor FlaggedColor() { return QColor(255, 200, 0); }

}  // namespace skeltrack::ui
