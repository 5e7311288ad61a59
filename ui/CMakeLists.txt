# skeltrack studio: the Qt + VTK desktop application's library. Only this
# folder (and app/studio_main.cc) includes Qt or VTK.
set(SKELTRACK_UI_ENGINE_DEPS skeltrack::io skeltrack::geometry skeltrack::util)
# Engine stages the studio calls, linked as they land.
foreach(lib edits reconstruction tracking evaluation skeleton calibration identification
    skeleton_tracker commands)
  if(TARGET skeltrack::${lib})
    list(APPEND SKELTRACK_UI_ENGINE_DEPS skeltrack::${lib})
  endif()
endforeach()

skeltrack_add_library(ui
  SOURCES
    binocular_dialog.cc
    calibration_dialog.cc
    camera_view.cc
    chart_widget.cc
    colors.cc
    labelling_dialog.cc
    labelling_model.cc
    main_window.cc
    marker_list_model.cc
    plots_dialog.cc
    review_session.cc
    scene_view.cc
    skeleton_motion.cc
    skeleton_sketch.cc
    studio_data.cc
    studio_paths.cc
    timeline_widget.cc
    track_run_dialog.cc
  DEPS
    ${SKELTRACK_UI_ENGINE_DEPS}
    Qt5::Widgets
    Qt5::Concurrent
    ${VTK_LIBRARIES}
    nlohmann_json::nlohmann_json
    fmt::fmt
    glog::glog)
set_target_properties(skeltrack_ui PROPERTIES AUTOMOC ON)
target_compile_definitions(skeltrack_ui PRIVATE
  SKELTRACK_BUILD_DEMO_DIR="${CMAKE_BINARY_DIR}/demo")
vtk_module_autoinit(TARGETS skeltrack_ui MODULES ${VTK_LIBRARIES})

# QtTest programs. GUI tests need a display: without one they run under
# xvfb-run (a real GL context for VTK), so plain `ctest` works everywhere.
find_program(SKELTRACK_XVFB_RUN xvfb-run)
function(skeltrack_add_qt_test name)
  if(NOT SKELTRACK_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  set_target_properties(${name} PROPERTIES AUTOMOC ON)
  target_link_libraries(${name} PRIVATE skeltrack::ui Qt5::Test ${ARG_DEPS})
  target_compile_definitions(${name} PRIVATE
    SKELTRACK_SHARED_DATA_DIR="${SKELTRACK_SHARED_DATA_DIR}"
    SKELTRACK_TEST_TMP_DIR="${CMAKE_BINARY_DIR}/test_tmp"
    SKELTRACK_STUDIO_BINARY="$<TARGET_FILE:skeltrack-studio>")
  skeltrack_target_options(${name})
  if(SKELTRACK_XVFB_RUN)
    add_test(NAME ${name} COMMAND sh -c
      "if [ -n \"$DISPLAY\" ]; then exec \"$0\"; else exec ${SKELTRACK_XVFB_RUN} -a -s '-screen 0 1920x1080x24' \"$0\"; fi"
      $<TARGET_FILE:${name}>)
  else()
    add_test(NAME ${name} COMMAND ${name})
  endif()
  set_tests_properties(${name} PROPERTIES LABELS "gui;${ARG_LABELS}" TIMEOUT 300)
endfunction()

skeltrack_add_qt_test(review_session_test SOURCES review_session_test.cc)

# A synthetic capture with a real track result, for the studio's tests.
if(TARGET skeltrack::tracking AND TARGET skeltrack::synthetic_scene)
  skeltrack_add_library(ui_fixture
    SOURCES studio_fixture.cc
    DEPS skeltrack::tracking skeltrack::synthetic_scene skeltrack::io skeltrack::commands
      skeltrack::simulation fmt::fmt)
endif()
if(TARGET skeltrack_ui_fixture)
  skeltrack_add_qt_test(main_window_test SOURCES main_window_test.cc DEPS skeltrack::ui_fixture)
endif()
if(TARGET skeltrack_ui_fixture)
  skeltrack_add_qt_test(studio_screenshot_test SOURCES studio_screenshot_test.cc
    DEPS skeltrack::ui_fixture)
  add_dependencies(studio_screenshot_test skeltrack-studio)
endif()
if(TARGET skeltrack_ui_fixture)
  skeltrack_add_qt_test(labelling_dialog_test SOURCES labelling_dialog_test.cc
    DEPS skeltrack::ui_fixture)
endif()
if(TARGET skeltrack_ui_fixture)
  # Tracks a simulated capture with the skeleton and calibrates a short motion.
  skeltrack_add_qt_test(skeleton_view_test SOURCES skeleton_view_test.cc
    DEPS skeltrack::ui_fixture LABELS slow)
endif()
if(TARGET skeltrack_ui_fixture)
  skeltrack_add_qt_test(plots_dialog_test SOURCES plots_dialog_test.cc DEPS skeltrack::ui_fixture)
endif()
