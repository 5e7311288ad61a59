#pragma once

#include <filesystem>
#include <string>

namespace skeltrack::ui {

// The bundled demo capture `name` ("karate", "calibration"), looked up in this
// order: $SKELTRACK_DEMO_DIR/<name>; <executable>/../demo/<name> (the build
// tree, where the build generates it); <executable>/../share/skeltrack/demo/
// <name> (installed); the build directory compiled in. Empty when absent.
std::filesystem::path DemoCaptureDir(const std::string& name);

// The folders DemoCaptureDir searches, for error messages.
std::string DemoSearchPathsText();

}  // namespace skeltrack::ui
