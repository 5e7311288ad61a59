#pragma once

#include <QVTKOpenGLNativeWidget.h>

#include <QColor>
#include <string>

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

#include "ui/display_state.h"
#include "ui/skeleton_motion.h"
#include "ui/studio_data.h"

namespace skeltrack::ui {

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
  // The result's fitted skeleton (null: none): drawn in every frame it has a
  // posture for, and it classifies the selected marker's rays.
  void SetSkeleton(std::shared_ptr<const SkeletonMotion> skeleton);
  // Shows or hides the skeleton and its solids.
  void SetSkeletonVisible(bool visible);
  // Redraws for the display state; `body` (may be null) replaces the
  // skeleton's posture of the frame.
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
  void ShowPoints(const PointsLayer& layer,
                  std::shared_ptr<const BodyPose> body = nullptr);
  // Frames the subject from the front-left, up axis up.
  void ResetView();
  // Number of markers drawn in the last ShowFrame (tests read it).
  int DrawnMarkerCount() const;
  // What the last redraw drew of the skeleton (tests read them): bone lines,
  // solids (cylinders and the head), solids highlighted as hit by a ray.
  int DrawnBoneCount() const;
  int DrawnSolidCount() const;
  int HighlightedSolidCount() const;
  // The selected marker's rays as last drawn (empty visibility: none).
  const MarkerRays& DrawnRays() const;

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
  // Updates the skeleton actors; `hit_segments` are highlighted.
  void DrawBody(const BodyPose* body, const std::vector<int>& hit_segments);

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skeltrack::ui
