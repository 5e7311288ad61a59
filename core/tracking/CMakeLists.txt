skeltrack_add_library(tracking
  SOURCES
    assignment.cc
    track_controller.cc
    track_report.cc
    track_steps.cc
    tracker_2d.cc
    tracker_3d.cc
  DEPS
    skeltrack::reconstruction
    skeltrack::util
    Eigen3::Eigen
    fmt::fmt
    glog::glog
  PRIVATE_DEPS
    nlohmann_json::nlohmann_json)

skeltrack_add_test(tracking_test
  SOURCES
    assignment_test.cc
    tracker_2d_test.cc
    tracker_3d_test.cc
    track_controller_test.cc
  DEPS skeltrack::tracking skeltrack::synthetic_scene nlohmann_json::nlohmann_json)
