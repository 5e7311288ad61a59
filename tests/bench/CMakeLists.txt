# Google Benchmark programs; results go to tests/bench/RESULTS.md.
skeltrack_add_benchmark(geometry_bench
  SOURCES geometry_bench.cc
  DEPS skeltrack::geometry)

skeltrack_add_benchmark(c3d_bench
  SOURCES c3d_bench.cc
  DEPS skeltrack::io)

skeltrack_add_benchmark(fitting_bench
  SOURCES fitting_bench.cc
  DEPS skeltrack::fitting)

skeltrack_add_benchmark(tracking_bench
  SOURCES tracking_bench.cc
  DEPS skeltrack::tracking skeltrack::synthetic_scene)

skeltrack_add_benchmark(simulator_bench
  SOURCES simulator_bench.cc
  DEPS skeltrack::simulation)
if(TARGET simulator_bench)
  target_compile_definitions(simulator_bench PRIVATE
    SKELTRACK_SHARED_DATA_DIR="${SKELTRACK_SHARED_DATA_DIR}")
endif()

skeltrack_add_benchmark(pipeline_bench
  SOURCES
    pipeline_bench.cc
    ${PROJECT_SOURCE_DIR}/core/pipeline/skeleton_tracker_test_scene.cc
  DEPS skeltrack::skeleton_tracker skeltrack::simulation)

if(SKELTRACK_GUI AND TARGET skeltrack::ui)
  skeltrack_add_benchmark(studio_bench
    SOURCES studio_bench.cc
    DEPS skeltrack::ui Qt5::Test)
  if(TARGET studio_bench)
    add_dependencies(studio_bench demo)
  endif()
endif()
