skeltrack_add_library(util
  SOURCES
    atomic_file.cc
    csv.cc
    error.cc
    resources.cc
  DEPS fmt::fmt)

skeltrack_add_test(util_test
  SOURCES
    atomic_file_test.cc
    csv_test.cc
    resources_test.cc
  DEPS skeltrack::util)
