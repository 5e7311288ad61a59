# Calibration from a calibration motion (Herda et al. 3.1-3.3): rigid marker
# sets, centres of rotation, skeleton initialisation, global fit, MODEL.json,
# the report's SVG plots.
skeltrack_add_library(calibration
  SOURCES
    calibration_model.cc
    bone_plausibility.cc
    calibration_report.cc
    calibrator.cc
    centre_of_rotation.cc
    joint_centres.cc
    missing_joint_bones.cc
    posture_restarts.cc
    joint_review.cc
    reattach.cc
    rigid_clusters.cc
    rigid_transform.cc
    skeleton_fit.cc
    svg_plot.cc
  DEPS
    skeltrack::fitting
    skeltrack::tracking
    skeltrack::skeleton
    skeltrack::io
    skeltrack::util
    Eigen3::Eigen
    Ceres::ceres
    nlohmann_json::nlohmann_json
    fmt::fmt
    glog::glog)

skeltrack_add_test(calibration_test
  SOURCES
    bone_plausibility_test.cc
    calibration_model_test.cc
    calibrator_test.cc
    centre_of_rotation_test.cc
    joint_centres_test.cc
    missing_joint_bones_test.cc
    posture_restarts_test.cc
    skeleton_fit_test.cc
  DEPS skeltrack::calibration)

# Calibrate's stop flag and progress, and the reviewer's per-joint verdicts.
skeltrack_add_test(calibrator_control_test
  SOURCES calibrator_control_test.cc
  DEPS skeltrack::calibration)

# Calibration of a real CMU trial, residuals on its calibration and held-out
# frames (skipped without ../shared/data).
skeltrack_add_test(calibrator_real_data_test
  SOURCES calibrator_real_data_test.cc
  DEPS skeltrack::calibration
  LABELS slow)
