# Small helpers so every module's CMakeLists reads the same way.

# Warnings and sanitizers every skeltrack target gets.
function(skeltrack_target_options target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic
    -Wno-missing-field-initializers)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC 12 reports false -Wrestrict/-Wstringop-overflow on std::string
    # concatenation at -O2 (GCC PR 105329, 105651).
    target_compile_options(${target} PRIVATE -Wno-restrict -Wno-stringop-overflow)
  endif()
  if(SKELTRACK_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(SKELTRACK_SANITIZE)
    # -O1 with line tables only: the sanitizer build compiles in a fraction
    # of the time of -O3 -g and still gives usable stack traces.
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined
      -fno-omit-frame-pointer -fno-sanitize-recover=undefined -O1 -g1)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()

# skeltrack_add_library(NAME SOURCES a.cc b.cc ... DEPS lib1 lib2 ...)
# Creates the static library skeltrack_NAME, includes from the repo root.
function(skeltrack_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(skeltrack_${name} STATIC ${ARG_SOURCES})
  add_library(skeltrack::${name} ALIAS skeltrack_${name})
  target_include_directories(skeltrack_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(skeltrack_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  target_compile_definitions(skeltrack_${name} PUBLIC
    SKELTRACK_RESOURCE_DIR="${SKELTRACK_RESOURCE_DIR}")
  skeltrack_target_options(skeltrack_${name})
endfunction()

# skeltrack_add_test(NAME SOURCES a_test.cc ... DEPS lib1 ...)
# A GoogleTest executable registered with CTest. Tests know where the shared
# data folder would be; they skip (and say so) when it is absent.
function(skeltrack_add_test name)
  if(NOT SKELTRACK_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main
    GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    SKELTRACK_SHARED_DATA_DIR="${SKELTRACK_SHARED_DATA_DIR}"
    SKELTRACK_TEST_TMP_DIR="${CMAKE_BINARY_DIR}/test_tmp")
  skeltrack_target_options(${name})
  include(GoogleTest)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS "${ARG_LABELS}")
endfunction()

# skeltrack_add_benchmark(NAME SOURCES a.cc ... DEPS lib1 ...)
function(skeltrack_add_benchmark name)
  if(NOT SKELTRACK_BENCH)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY
    ${CMAKE_BINARY_DIR}/bin/bench)
  skeltrack_target_options(${name})
endfunction()
