skeltrack_add_library(geometry
  SOURCES
    camera.cc
  DEPS Eigen3::Eigen skeltrack::util
  PRIVATE_DEPS glog::glog)

skeltrack_add_test(geometry_test
  SOURCES
    camera_test.cc
  DEPS skeltrack::geometry)
