#pragma once

namespace skeltrack::ui {

// What the user is looking at, shared by every view of the main window. A
// plain value: the main window owns it and hands copies to the views.
struct DisplayState {
  int frame = 0;
  int selected_label = -1;       // result label index, -1 for none
  int hovered_label = -1;        // result label index under the mouse
  int selected_camera = -1;      // camera of the selected centroid
  int selected_centroid = -1;    // centroid index in that camera's frame list
  bool color_by_source = false;  // false: by label
  bool show_truth = false;       // truth/markers.csv overlay (simulated captures)
  bool show_all_labels = false;  // label text for every marker in 3-D
  int trail_frames = 15;         // length of the 3-D trails, frames
};

}  // namespace skeltrack::ui
