# The skeleton-and-marker model: skeleton definition (TOML), forward
# kinematics templates, marker model, body solids, BVH export.
set(SKELTRACK_SKELETON_DEPS skeltrack::util Eigen3::Eigen
  PkgConfig::TOMLPLUSPLUS nlohmann_json::nlohmann_json fmt::fmt glog::glog)

skeltrack_add_library(skeleton
  SOURCES
    forward_kinematics.cc
    skeleton.cc
  DEPS ${SKELTRACK_SKELETON_DEPS})

skeltrack_add_test(skeleton_test
  SOURCES
    forward_kinematics_test.cc
    skeleton_test.cc
  DEPS skeltrack::skeleton Ceres::ceres)
