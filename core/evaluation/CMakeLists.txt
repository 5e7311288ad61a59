# Scoring of track results and calibration models against simulator truth (issue 3).
skeltrack_add_library(evaluation
  SOURCES
    evaluation.cc
    model_scoring.cc
  DEPS
    skeltrack::io
    skeltrack::geometry
    skeltrack::util
    Eigen3::Eigen
    fmt::fmt
    nlohmann_json::nlohmann_json)

skeltrack_add_test(evaluation_test
  SOURCES
    evaluation_test.cc
  DEPS skeltrack::evaluation skeltrack::simulation)

if(TARGET skeltrack::calibration)
  skeltrack_add_test(model_scoring_test
    SOURCES
      model_scoring_test.cc
    DEPS skeltrack::evaluation skeltrack::simulation skeltrack::calibration
    LABELS slow)
endif()
