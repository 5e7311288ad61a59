#pragma once

#include <QDialog>
#include <QFutureWatcher>
#include <filesystem>
#include <memory>

#include <optional>
#include <string>
#include <vector>

#include "core/calibration/calibration_model.h"
#include "core/calibration/joint_centres.h"
#include "core/io/marker_trajectories.h"
#include "ui/skeleton_motion.h"
#include "ui/studio_data.h"

class QLabel;
class QSlider;
class QTabWidget;
class QTableWidget;

namespace skeltrack::ui {

class ChartWidget;
class SceneView;

// The calibration motion as the inspection shows it: the labelled
// trajectories calibration used (the model's `source`, when it is a
// trajectories file) and the fitted skeleton over them (skeleton.bvh of the
// calibration report), one body per trajectory frame.
struct CalibrationMotion {
  std::shared_ptr<const MarkerTrajectories> trajectories;  // null: not readable
  std::filesystem::path bvh_path;                          // "" when none found
  std::vector<std::shared_ptr<const BodyPose>> bodies;     // per trajectory frame
  std::shared_ptr<const CaptureSnapshot> scene;  // no cameras: the floor and view
  QString note;                                  // what was found, or why not
};

// A MODEL.json read on a worker (or the error), with its calibration motion.
struct LoadedModel {
  std::shared_ptr<const CalibrationModel> model;
  CalibrationMotion motion;
  QString error;
};

// Reads the calibration motion of a model saved at `model_path`: the
// trajectories of model.source (.c3d, .trc, markers.csv) and the first
// skeleton.bvh of MODEL_DIR/report, MODEL_DIR. Missing files leave the
// corresponding part empty (with a note); never throws.
CalibrationMotion LoadCalibrationMotion(const std::filesystem::path& model_path,
                                        const CalibrationModel& model);

// The marker set a model was calibrated with, from its marker model (label,
// joint, segment), for re-running calibration steps.
MarkerSet MarkerSetOfModel(const CalibrationModel& model);

// Re-estimates one joint's centre on the calibration motion with `options`
// (core/calibration EstimateJointCentres over the key joints up to and
// including `joint`, whose parents' centres it needs: Herda et al. 3.2).
// nullopt when `joint` is not a key joint of `options`.
std::optional<JointCentreEstimate> ReestimateJointCentre(
    const MarkerTrajectories& trajectories, const CalibrationModel& model,
    const std::string& joint, const JointCentreOptions& options);

// The reviewer's verdict on one joint of the model.
struct JointReview {
  std::string joint;
  bool accepted = false;
  // The last re-run's result (method, residual, coverage), when re-run.
  std::optional<JointCentreEstimate> rerun;
};

// Calibration inspection (after `calibrate`, or opening MODEL.json): tables
// and VTK charts of the bone lengths fitted against the anthropometric prior,
// per joint the centre-of-rotation residual and coverage, per marker the
// marker-to-joint distance distribution, the rigidity of each marker set,
// and the fitted skeleton drawn in 3-D over the calibration motion. Per
// joint: accept, or re-run its centre estimate with the options shown; the
// verdicts are saved beside the model (MODEL.review.json, atomically).
class CalibrationDialog : public QDialog {
  Q_OBJECT

 public:
  explicit CalibrationDialog(const std::filesystem::path& model_path,
                             QWidget* parent = nullptr);
  ~CalibrationDialog() override;
  std::shared_ptr<const CalibrationModel> model() const { return model_; }
  const CalibrationMotion& motion() const { return motion_; }
  SceneView* scene_view() const { return scene_; }
  const std::vector<JointReview>& review() const { return review_; }
  JointCentreOptions& joint_options() { return joint_options_; }
  // Where the verdicts are saved.
  std::filesystem::path ReviewFile() const;

  // Brings the 3-D page (the skeleton over the calibration motion) forward.
  void ShowSkeletonPage();
  // Brings the joint-centre page (accept / re-run) forward.
  void ShowJointsPage();
  // Shows a frame of the calibration motion in the 3-D view (clamped);
  // returns the frame shown.
  int ShowMotionFrame(int frame);
  // Marks a joint accepted (with its re-run result, if any) and saves.
  void AcceptJoint(const std::string& joint);
  // Re-estimates a joint's centre on a worker; JointRerun() follows.
  void RerunJoint(const std::string& joint);

 signals:
  void Ready(bool ok);
  void JointRerun(const QString& joint, bool ok);

 private:
  void OnLoaded();
  void ShowMarker(int row);
  void ShowReview(int row);
  void SaveReview();
  int JointRow(const std::string& joint) const;

  std::filesystem::path path_;
  std::shared_ptr<const CalibrationModel> model_;
  QFutureWatcher<LoadedModel>* watcher_ = nullptr;
  QLabel* summary_ = nullptr;
  QTableWidget* bones_ = nullptr;
  QTableWidget* joints_ = nullptr;
  QTableWidget* markers_ = nullptr;
  QTableWidget* sets_ = nullptr;
  ChartWidget* bone_chart_ = nullptr;
  ChartWidget* joint_chart_ = nullptr;
  ChartWidget* marker_chart_ = nullptr;
  ChartWidget* set_chart_ = nullptr;
  CalibrationMotion motion_;
  SceneView* scene_ = nullptr;
  QSlider* frame_slider_ = nullptr;
  QLabel* frame_label_ = nullptr;
  QWidget* skeleton_page_ = nullptr;
  QTabWidget* tabs_ = nullptr;
  std::vector<JointReview> review_;
  JointCentreOptions joint_options_;
  struct Rerun {
    std::string joint;
    std::optional<JointCentreEstimate> estimate;
    QString error;
  };
  QFutureWatcher<Rerun>* rerun_watcher_ = nullptr;
};

}  // namespace skeltrack::ui
