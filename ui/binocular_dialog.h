#pragma once

#include <QDialog>
#include <memory>
#include <vector>

#include "ui/labelling_model.h"
#include "ui/studio_data.h"

class QLabel;
class QHBoxLayout;

namespace skeltrack::ui {

class CameraView;

// Binocular-match confirmation (Herda et al. 2.4 step 1 makes binocular
// points when trinocular ones are too few; a person confirms them in the
// first frame): for each binocular point of the labelling model, the two
// camera views cropped around its centroids with each other's epipolar
// curve, the 3-D point, and accept / reject / the other candidate (another
// centroid on the epipolar band, re-triangulated by core's Reconstructor).
class BinocularDialog : public QDialog {
  Q_OBJECT

 public:
  BinocularDialog(std::shared_ptr<const CaptureSnapshot> capture, LabellingModel* model,
                  QWidget* parent = nullptr);

  // The binocular points under review (indices into the model's points).
  const std::vector<int>& points() const { return points_; }
  int current() const { return current_; }
  // The actions of the buttons.
  void Accept();
  void Reject();
  // Switches the second camera's centroid to the next candidate on the band;
  // false when there is no other candidate.
  bool OtherCandidate();
  // Other centroids of the second camera within the band, for the test.
  const std::vector<int>& candidates() const { return candidates_; }

 private:
  void Show(int index);
  void Next();

  std::shared_ptr<const CaptureSnapshot> capture_;
  LabellingModel* model_;
  std::vector<int> points_;
  int current_ = 0;
  std::vector<int> candidates_;  // centroid indices of camera b, current first
  int candidate_ = 0;
  QHBoxLayout* views_layout_ = nullptr;
  CameraView* view_a_ = nullptr;
  CameraView* view_b_ = nullptr;
  QLabel* info_ = nullptr;
};

}  // namespace skeltrack::ui
