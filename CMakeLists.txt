cmake_minimum_required(VERSION 3.22)
# Debian's VTK config needs the C language enabled.
project(skeltrack VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Skeleton-based optical motion capture")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SKELTRACK_GUI "Build the Qt + VTK studio" ON)
option(SKELTRACK_TESTS "Build the tests" ON)
option(SKELTRACK_BENCH "Build the Google Benchmark programs" ON)
option(SKELTRACK_WERROR "Treat warnings as errors" OFF)
option(SKELTRACK_SANITIZE "Build with ASan and UBSan" OFF)
option(SKELTRACK_FUZZ "Build libFuzzer targets (needs clang)" OFF)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

include(cmake/SkeltrackHelpers.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(glog REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPLUSPLUS REQUIRED IMPORTED_TARGET tomlplusplus)
find_package(Threads REQUIRED)

if(SKELTRACK_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()
if(SKELTRACK_BENCH)
  find_package(benchmark REQUIRED)
endif()

if(SKELTRACK_GUI)
  find_package(Qt5 5.15 REQUIRED COMPONENTS Core Gui Widgets Test Concurrent)
  # Debian's VTK is built with MPI; its config needs MPI found first.
  find_package(MPI REQUIRED COMPONENTS C)
  find_package(VTK 9.1 REQUIRED COMPONENTS
    CommonCore CommonDataModel FiltersSources FiltersCore RenderingCore
    RenderingOpenGL2 RenderingFreeType RenderingAnnotation RenderingLabel
    InteractionStyle InteractionWidgets GUISupportQt ChartsCore ViewsContext2D
    RenderingContext2D RenderingContextOpenGL2 IOImage)
endif()

# Where the resources live in the source tree; the binaries also look beside
# themselves (../share/skeltrack) once installed.
set(SKELTRACK_RESOURCE_DIR ${CMAKE_SOURCE_DIR}/resources)
set(SKELTRACK_SHARED_DATA_DIR ${CMAKE_SOURCE_DIR}/../shared/data)

add_subdirectory(core)
add_subdirectory(app)
if(SKELTRACK_GUI)
  add_subdirectory(ui)
endif()
if(SKELTRACK_TESTS OR SKELTRACK_FUZZ)
  add_subdirectory(tests)
endif()
add_subdirectory(packaging)
