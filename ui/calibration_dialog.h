#pragma once

#include <QDialog>
#include <QFutureWatcher>
#include <atomic>
#include <filesystem>
#include <memory>

#include <optional>
#include <string>
#include <vector>

#include "core/calibration/calibration_model.h"
#include "core/calibration/calibrator.h"
#include "core/calibration/joint_centres.h"
#include "core/calibration/joint_review.h"
#include "core/io/marker_trajectories.h"
#include "ui/skeleton_motion.h"
#include "ui/studio_data.h"

class QLabel;
class QProgressBar;
class QPushButton;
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
// (core/calibration EstimateJointCentres over the default key joints up to
// and including `joint`, whose parents' centres it needs, with `options` for
// `joint` alone, as a rebuild with the re-run verdict does: Herda et al.
// 3.2). nullopt when `joint` is not a key joint of `options`.
std::optional<JointCentreEstimate> ReestimateJointCentre(
    const MarkerTrajectories& trajectories, const CalibrationModel& model,
    const std::string& joint, const JointCentreOptions& options);

// The reviewer's verdict on one joint of the model.
struct JointReview {
  std::string joint;
  bool accepted = false;  // (with a re-run: the re-run is accepted)
  bool rejected = false;  // the functional estimate is dropped for the fallback
  // The options of the re-run verdict (the last re-run's, or those of the
  // review file), when re-run.
  std::optional<JointCentreOptions> rerun_options;
  // The last re-run's result (method, residual, coverage), when re-run here.
  std::optional<JointCentreEstimate> rerun;
};

// The verdicts as core/calibration applies them (CalibrationOptions::
// joint_reviews): rejected, else re-run with its options, else accepted;
// joints without a verdict are left out.
JointCentreReviews ReviewsOf(const std::vector<JointReview>& review);

// What rebuilding a model produced: the new model and its calibration
// motion (null model when stopped or failed), or the error.
struct RebuildOutcome {
  LoadedModel loaded;
  bool stopped = false;
  QString error;
  QString log;  // what was written
};

// Calibrates the model at `model_path` again from its calibration motion
// (`trajectories`, the model's marker model as marker set) with `options`
// (their joint_reviews: the reviewer's verdicts; core Calibrate, Herda et
// al. 3.1-3.3), fits the motion for the 3-D view, and only when all of it
// completed writes MODEL.json atomically, keeping the previous one as
// MODEL.json.bak, the fitted motion as `bvh_path` (MODEL_DIR/report/
// skeleton.bvh when empty) and, when MODEL_DIR/report/report.json exists,
// the report again (core/calibration WriteCalibrationReport). Safe on a worker thread:
// `progress` is called from it, `stop` ends it (nothing written, `stopped`). Never
// throws.
RebuildOutcome RebuildCalibration(const std::filesystem::path& model_path,
                                  const CalibrationModel& model,
                                  const MarkerTrajectories& trajectories,
                                  const CalibrationOptions& options,
                                  const std::filesystem::path& bvh_path,
                                  const CalibrationProgressCallback& progress,
                                  const std::atomic<bool>* stop);

// Calibration inspection (after `calibrate`, or opening MODEL.json): tables
// and VTK charts of the bone lengths fitted against the anthropometric prior,
// per joint the centre-of-rotation residual and coverage, per marker the
// marker-to-joint distance distribution, the rigidity of each marker set,
// and the fitted skeleton drawn in 3-D over the calibration motion. Per
// joint: accept, reject, or re-run its centre estimate with the options
// shown; the verdicts are saved beside the model (MODEL.review.json,
// atomically, the file `skeltrack calibrate --review` reads) and "Rebuild
// model" calibrates again with them on a worker (progress, cancel), writes
// MODEL.json (the previous kept as MODEL.json.bak) and reloads the inspection.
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
  // Where a rebuild keeps the model it replaces.
  std::filesystem::path BackupFile() const;
  // The calibration options of a rebuild (the verdicts are added to them).
  CalibrationOptions& rebuild_options() { return rebuild_options_; }
  const RebuildOutcome& last_rebuild() const { return last_rebuild_; }
  bool rebuilding() const;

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
  // Rejects a joint's functional centre (its fallback is used) and saves.
  void RejectJoint(const std::string& joint);
  // Calibrates again with the verdicts on a worker (RebuildCalibration);
  // Rebuilt() follows, after the inspection reloaded the new model.
  void RebuildModel();
  // Stops a running rebuild (nothing is written).
  void CancelRebuild();

 signals:
  void Ready(bool ok);
  void JointRerun(const QString& joint, bool ok);
  void Rebuilt(bool ok);

 private:
  void OnLoaded();
  void Populate(const LoadedModel& loaded);
  void RestoreReview();
  void OnRebuildProgress(const CalibrationProgress& progress);
  void OnRebuilt();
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
    JointCentreOptions options;
    std::optional<JointCentreEstimate> estimate;
    QString error;
  };
  QFutureWatcher<Rerun>* rerun_watcher_ = nullptr;
  CalibrationOptions rebuild_options_;
  RebuildOutcome last_rebuild_;
  std::atomic<bool> rebuild_stop_{false};
  QFutureWatcher<RebuildOutcome>* rebuild_watcher_ = nullptr;
  QProgressBar* rebuild_bar_ = nullptr;
  QLabel* rebuild_label_ = nullptr;
  QPushButton* rebuild_button_ = nullptr;
  QPushButton* cancel_rebuild_button_ = nullptr;
};

}  // namespace skeltrack::ui
