skeltrack_add_library(util
  SOURCES
    atomic_file.cc
    csv.cc
    error.cc
    json.cc
    resources.cc
  DEPS fmt::fmt nlohmann_json::nlohmann_json)

skeltrack_add_test(util_test
  SOURCES
    atomic_file_test.cc
    csv_test.cc
    json_test.cc
    resources_test.cc
    small_vector_test.cc
  DEPS skeltrack::util)
