# The skeleton-based marker inventory (Herda et al. 2.2.3 and 2.4): visibility
# and occlusion tests, monocular reconstruction, closest-limb identification,
# binding and prediction.
skeltrack_add_library(identification
  SOURCES
    body_state.cc
    body_state_builder.cc
    inventory_geometry.cc
    label_state.cc
    marker_discovery.cc
    marker_inventory.cc
    partner_distances.cc
    visibility.cc
  DEPS
    skeltrack::geometry
    skeltrack::io
    skeltrack::reconstruction
    skeltrack::skeleton
    skeltrack::util
    Eigen3::Eigen
    glog::glog)

skeltrack_add_test(identification_test
  SOURCES
    body_state_builder_test.cc
    inventory_geometry_test.cc
    marker_discovery_test.cc
    marker_inventory_test.cc
    partner_distances_test.cc
    visibility_test.cc
  DEPS skeltrack::identification)
