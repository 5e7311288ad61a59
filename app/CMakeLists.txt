configure_file(version.h.in ${CMAKE_BINARY_DIR}/generated/app/version.h @ONLY)

# The CLI commands are a library: the tests call them directly.
skeltrack_add_library(commands
  SOURCES
    commands/calibrate.cc
    commands/command.cc
    commands/commands.cc
    commands/convert.cc
    commands/evaluate.cc
    commands/inspect.cc
    commands/simulate.cc
    commands/track.cc
    commands/track_model.cc
  DEPS
    skeltrack::util
    skeltrack::io
    skeltrack::simulation
    skeltrack::evaluation
    skeltrack::tracking
    skeltrack::calibration
    skeltrack::skeleton_tracker
    CLI11::CLI11
    fmt::fmt
    glog::glog)
target_include_directories(skeltrack_commands PUBLIC ${CMAKE_BINARY_DIR}/generated)

add_executable(skeltrack main.cc)
target_link_libraries(skeltrack PRIVATE skeltrack::commands)
skeltrack_target_options(skeltrack)
install(TARGETS skeltrack RUNTIME DESTINATION bin)

# The bundled demo (recipe and seeds: resources/demo/generate.sh): captures of
# the procedural subject made by this build's own simulator, in
# build/demo/{calibration,karate}, so `dev.sh run` needs nothing outside the project.
set(SKELTRACK_DEMO_DIR ${CMAKE_BINARY_DIR}/demo)
# It then calibrates the model and tracks karate with it (MODEL.json, out/).
add_custom_command(
  OUTPUT ${SKELTRACK_DEMO_DIR}/calibration/capture.toml ${SKELTRACK_DEMO_DIR}/karate/capture.toml
    ${SKELTRACK_DEMO_DIR}/calibration/MODEL.json ${SKELTRACK_DEMO_DIR}/karate/out/markers.csv
  COMMAND ${CMAKE_SOURCE_DIR}/resources/demo/generate.sh $<TARGET_FILE:skeltrack>
    ${SKELTRACK_DEMO_DIR}
  DEPENDS skeltrack ${CMAKE_SOURCE_DIR}/resources/demo/generate.sh
    ${CMAKE_SOURCE_DIR}/resources/subject/default_markerset.toml
    ${CMAKE_SOURCE_DIR}/resources/skeleton/default_skeleton.toml
  COMMENT "Generating the demo captures in ${SKELTRACK_DEMO_DIR}"
  VERBATIM)
add_custom_target(demo ALL DEPENDS ${SKELTRACK_DEMO_DIR}/calibration/capture.toml
  ${SKELTRACK_DEMO_DIR}/karate/capture.toml ${SKELTRACK_DEMO_DIR}/calibration/MODEL.json
  ${SKELTRACK_DEMO_DIR}/karate/out/markers.csv)

skeltrack_add_test(commands_test
  SOURCES
    commands/convert_test.cc
    commands/inspect_test.cc
  DEPS skeltrack::commands)

skeltrack_add_test(evaluate_command_test
  SOURCES
    commands/evaluate_test.cc
  DEPS skeltrack::commands nlohmann_json::nlohmann_json)

skeltrack_add_test(calibrate_command_test
  SOURCES
    commands/calibrate_test.cc
  DEPS skeltrack::commands nlohmann_json::nlohmann_json)

# calibrate's stop flag and --review (the studio's per-joint verdicts).
skeltrack_add_test(calibrate_review_test
  SOURCES
    commands/calibrate_review_test.cc
  DEPS skeltrack::commands nlohmann_json::nlohmann_json)
if(TARGET calibrate_review_test)
  # Ctrl-C of the real binary.
  target_compile_definitions(calibrate_review_test PRIVATE
    SKELTRACK_CLI_BINARY="$<TARGET_FILE:skeltrack>")
  add_dependencies(calibrate_review_test skeltrack)
endif()

# simulate -> calibrate -> scored against truth (issue 5's bars), ~30 s.
skeltrack_add_test(calibrate_simulated_test
  SOURCES
    commands/calibrate_simulated_test.cc
  DEPS skeltrack::commands nlohmann_json::nlohmann_json
  LABELS slow)

skeltrack_add_test(simulate_command_test
  SOURCES
    commands/simulate_test.cc
  DEPS skeltrack::commands)

skeltrack_add_test(track_command_test
  SOURCES
    commands/track_test.cc
  DEPS skeltrack::commands skeltrack::synthetic_scene nlohmann_json::nlohmann_json)

skeltrack_add_test(track_real_data_test
  SOURCES
    commands/track_real_data_test.cc
  DEPS skeltrack::tracking skeltrack::simulation skeltrack::evaluation)

# The studio (Qt + VTK); its library is ui/.
if(SKELTRACK_GUI)
  add_executable(skeltrack-studio studio_main.cc)
  target_link_libraries(skeltrack-studio PRIVATE skeltrack_ui)
  target_include_directories(skeltrack-studio PRIVATE ${CMAKE_BINARY_DIR}/generated)
  skeltrack_target_options(skeltrack-studio)
  install(TARGETS skeltrack-studio RUNTIME DESTINATION bin)
endif()
