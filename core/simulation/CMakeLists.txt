# The capture simulator (issue 3): camera rigs, body occlusion, the optical
# system's corruption, the procedural subject and its motions.
skeltrack_add_library(simulation
  SOURCES
    body_model.cc
    motion_generator.cc
    procedural_subject.cc
    rig.cc
    simulator.cc
  DEPS
    skeltrack::skeleton
    skeltrack::io
    skeltrack::geometry
    skeltrack::util
    Eigen3::Eigen
    PkgConfig::TOMLPLUSPLUS
    fmt::fmt
    nlohmann_json::nlohmann_json
    glog::glog)

skeltrack_add_test(simulation_test
  SOURCES
    simulation_test.cc
  DEPS skeltrack::simulation)
