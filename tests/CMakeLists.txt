# Tests live beside the code (foo_test.cc next to foo.cc); this folder holds
# the benchmarks, the fuzz targets and the end-to-end tests across modules.
add_subdirectory(bench)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt AND SKELTRACK_FUZZ)
  add_subdirectory(fuzz)
endif()
