skeltrack_add_library(reconstruction
  SOURCES
    epipolar_index.cc
    floor.cc
    frame_observations.cc
    reconstructed_point.cc
    camera_refinement.cc
    reconstructor.cc
    static_reflections.cc
  DEPS
    skeltrack::geometry
    skeltrack::util
    Eigen3::Eigen
    fmt::fmt
    glog::glog)

# Synthetic rigs and scenes for the tests and benchmarks of reconstruction and
# tracking (the realistic simulator is core/simulation).
skeltrack_add_library(synthetic_scene
  SOURCES
    synthetic_scene.cc
  DEPS
    skeltrack::geometry
    Eigen3::Eigen
    glog::glog)

skeltrack_add_test(reconstruction_test
  SOURCES
    camera_refinement_test.cc
    epipolar_index_test.cc
    floor_test.cc
    reconstructor_test.cc
    static_reflections_test.cc
  DEPS skeltrack::reconstruction skeltrack::synthetic_scene)
