#pragma once

#include <QVTKOpenGLNativeWidget.h>

#include <QColor>
#include <string>

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

#include "ui/display_state.h"
#include "ui/studio_data.h"

namespace skeltrack::ui {

// A body posture to draw in the 3-D view: bones as cylinders, the head as a
// sphere (from the fitted skeleton; world coordinates, mm).
struct BodyPose {
  struct Bone {
    Eigen::Vector3d from_in_world = Eigen::Vector3d::Zero();
    Eigen::Vector3d to_in_world = Eigen::Vector3d::Zero();
    double radius_mm = 30.0;
  };
  std::vector<Bone> bones;
  std::optional<Eigen::Vector3d> head_center_in_world;
  double head_radius_mm = 100.0;
};

// How the line from a marker to one camera fares.
enum class RayVisibility {
  kSeen,       // the camera contributed a centroid to the marker
  kOccluded,   // in view and facing it, but a body solid blocks the line
  kFacesAway,  // the marker's normal points away from the camera
  kOutOfView,  // the marker projects outside the image
  kNotSeen,    // in view, no centroid, no body model to say why
};

// The rays of the selected marker to every camera (capture camera order).
struct MarkerRays {
  Eigen::Vector3d marker_in_world = Eigen::Vector3d::Zero();
  std::vector<RayVisibility> visibility;
  // Where the ray first enters a body solid (kOccluded only).
  std::vector<std::optional<Eigen::Vector3d>> solid_hit_in_world;
};

// Classifies the rays of result label `label` in `frame` by the cameras that
// contributed and the image bounds; a body model refines kNotSeen later.
MarkerRays ClassifyMarkerRays(const CaptureSnapshot& capture,
                              const ResultSnapshot& result, int frame, int label);

// The 3-D view (VTK in a QVTKOpenGLNativeWidget): markers coloured by label or
// source, labels on hover and selection, short trails, the fitted skeleton,
// camera frusta, a floor grid, and the selected marker's rays to every camera.
// Left drag orbits, right drag / wheel zooms, middle drag pans; a click picks.
// It keeps VTK actors in sync with immutable snapshots (Slicer's displayable
// manager pattern) and holds no engine state.
class SceneView : public QVTKOpenGLNativeWidget {
  Q_OBJECT

 public:
  explicit SceneView(QWidget* parent = nullptr);
  ~SceneView() override;

  void SetCapture(std::shared_ptr<const CaptureSnapshot> capture);
  void SetResult(std::shared_ptr<const ResultSnapshot> result);
  // Redraws for the display state; `body` may be null (no skeleton yet).
  void ShowFrame(const DisplayState& state,
                 std::shared_ptr<const BodyPose> body = nullptr);
  // Anonymous points (the labelling dialog) drawn instead of a result's
  // markers, coloured as given, with text beside those that have some; a
  // click emits PointPicked(index).
  struct PointsLayer {
    std::vector<Eigen::Vector3d> positions_mm;
    std::vector<QColor> colors;
    std::vector<std::string> texts;  // "" for none
    int highlighted = -1;
  };
  void ShowPoints(const PointsLayer& layer);
  // Frames the subject from the front-left, up axis up.
  void ResetView();
  // Number of markers drawn in the last ShowFrame (tests read it).
  int DrawnMarkerCount() const;

 signals:
  void MarkerPicked(int label);  // -1: clicked on nothing
  void PointPicked(int index);   // in ShowPoints mode; -1: nothing
  void MarkerHovered(int label);

 protected:
  bool event(QEvent* event) override;

 private:
  // Label under a widget point within a few pixels, or -1.
  int LabelAt(const QPoint& point) const;
  void RebuildStatic();

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skeltrack::ui
