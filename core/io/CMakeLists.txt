skeltrack_add_library(io
  SOURCES
    c3d.cc
    capture.cc
    marker_trajectories.cc
    markerset.cc
    track_result.cc
    trajectory_io.cc
    toml_reader.cc
    trc.cc
    truth.cc
  DEPS
    skeltrack::util
    skeltrack::geometry
    Eigen3::Eigen
    PkgConfig::TOMLPLUSPLUS
    fmt::fmt
    nlohmann_json::nlohmann_json
    glog::glog)

skeltrack_add_test(io_test
  SOURCES
    c3d_test.cc
    track_result_test.cc
    trajectory_io_test.cc
    trc_test.cc
  DEPS skeltrack::io)

skeltrack_add_test(io_capture_test
  SOURCES
    capture_test.cc
    markerset_test.cc
  DEPS skeltrack::io)
