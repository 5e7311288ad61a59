# Review edits of a track result and the studio's session file (pure C++, no
# Qt: the studio's undo commands wrap these).
skeltrack_add_library(edits
  SOURCES
    edits.cc
    session.cc
  DEPS
    skeltrack::io
    skeltrack::util
    nlohmann_json::nlohmann_json
    fmt::fmt)

skeltrack_add_test(edits_test
  SOURCES
    edits_test.cc
    session_test.cc
  DEPS skeltrack::edits)

# The skeleton-based tracking loop (Herda et al. 2.2.3, 2.4): baseline steps,
# visibility tests, marker inventory, skeleton fit.
skeltrack_add_library(skeleton_tracker
  SOURCES
    gap_fill.cc
    gap_prediction.cc
    skeleton_tracker.cc
  DEPS
    skeltrack::tracking
    skeltrack::identification
    skeltrack::fitting
    skeltrack::calibration
    skeltrack::skeleton
    skeltrack::io
    nlohmann_json::nlohmann_json
    fmt::fmt
    glog::glog)

skeltrack_add_test(skeleton_tracker_test
  SOURCES
    skeleton_tracker_test.cc
    skeleton_tracker_test_scene.cc
  DEPS skeltrack::skeleton_tracker skeltrack::simulation skeltrack::evaluation)

# The offline fill of model-placed runs.
skeltrack_add_test(gap_fill_test
  SOURCES
    gap_fill_test.cc
  DEPS skeltrack::skeleton_tracker)

# Re-running the skeleton prediction over a gap, against truth and a spline.
skeltrack_add_test(gap_prediction_test
  SOURCES
    gap_prediction_test.cc
  DEPS skeltrack::skeleton_tracker skeltrack::edits skeltrack::simulation)

# The same on a capture simulated from a real trial (skips without ../shared/data;
# ~30-45 s, most of it calibrating the model).
skeltrack_add_test(skeleton_tracker_real_data_test
  SOURCES
    skeleton_tracker_real_data_test.cc
  DEPS skeltrack::skeleton_tracker skeltrack::simulation skeltrack::evaluation
    fmt::fmt
  LABELS slow)
