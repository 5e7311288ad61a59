# libFuzzer targets for the readers of user files (C3D, the capture format's
# CSV and TOML files). Built only with -DSKELTRACK_FUZZ=ON and clang; the
# binaries go to bin/fuzz, and .ci/run gives each a short run.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "SKELTRACK_FUZZ=ON needs clang (-DCMAKE_CXX_COMPILER=clang++-14)")
endif()

# The libraries under test get coverage instrumentation and the sanitizers;
# undefined behaviour aborts so that libFuzzer reports it as a finding.
set(SKELTRACK_FUZZ_SANITIZERS address,undefined)
foreach(lib skeltrack_util skeltrack_geometry skeltrack_io)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link,${SKELTRACK_FUZZ_SANITIZERS}
    -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
endforeach()

function(skeltrack_add_fuzzer name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE skeltrack::io)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,${SKELTRACK_FUZZ_SANITIZERS}
    -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,${SKELTRACK_FUZZ_SANITIZERS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY
    ${CMAKE_BINARY_DIR}/bin/fuzz)
  skeltrack_target_options(${name})
endfunction()

skeltrack_add_fuzzer(c3d_fuzz c3d_fuzz.cc)
skeltrack_add_fuzzer(csv_fuzz csv_fuzz.cc fuzz_file.cc)
skeltrack_add_fuzzer(toml_fuzz toml_fuzz.cc fuzz_file.cc)
