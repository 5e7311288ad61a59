skeltrack_add_library(geometry
  SOURCES
    camera.cc
    epipolar.cc
    intersection.cc
    triangulation.cc
  DEPS Eigen3::Eigen skeltrack::util
  PRIVATE_DEPS glog::glog fmt::fmt)

skeltrack_add_test(geometry_test
  SOURCES
    camera_test.cc
    epipolar_test.cc
    intersection_test.cc
    triangulation_test.cc
  DEPS skeltrack::geometry)
