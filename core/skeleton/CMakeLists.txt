# The skeleton-and-marker model: skeleton definition (TOML), forward
# kinematics templates, marker model, body solids, BVH export.
set(SKELTRACK_SKELETON_DEPS skeltrack::io skeltrack::geometry skeltrack::util Eigen3::Eigen
  PkgConfig::TOMLPLUSPLUS nlohmann_json::nlohmann_json fmt::fmt glog::glog)

skeltrack_add_library(skeleton
  SOURCES
    body_solids.cc
    bvh.cc
    forward_kinematics.cc
    marker_model.cc
    skeleton.cc
  DEPS ${SKELTRACK_SKELETON_DEPS})

skeltrack_add_test(skeleton_test
  SOURCES
    body_solids_test.cc
    bvh_test.cc
    forward_kinematics_test.cc
    marker_model_test.cc
    markerset_templates_test.cc
    skeleton_test.cc
  DEPS skeltrack::skeleton Ceres::ceres)
