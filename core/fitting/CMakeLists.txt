# Per-frame least-squares fit of the skeleton to joint centres or markers
# (Ceres). The autodiff cost functors live in cost_functions.cc only.
skeltrack_add_library(fitting
  SOURCES
    cost_functions.cc
    skeleton_fitter.cc
    synthetic_markers.cc
  DEPS skeltrack::skeleton Ceres::ceres
  PRIVATE_DEPS fmt::fmt glog::glog)

skeltrack_add_test(fitting_test
  SOURCES
    cost_functions_test.cc
    skeleton_fitter_test.cc
  DEPS skeltrack::fitting)
