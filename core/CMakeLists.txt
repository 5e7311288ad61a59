# The engine, one folder per pipeline stage, bottom to top. Nothing here links
# Qt or VTK (CI greps for it).
set(SKELTRACK_CORE_STAGES
  util geometry io reconstruction tracking skeleton identification fitting
  calibration simulation evaluation pipeline)
foreach(stage IN LISTS SKELTRACK_CORE_STAGES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/CMakeLists.txt)
    add_subdirectory(${stage})
  endif()
endforeach()
