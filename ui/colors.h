#pragma once

#include <QColor>

#include "core/io/track_result.h"

namespace skeltrack::ui {

// A distinct colour per label index: hues spaced by the golden angle so that
// neighbouring labels differ (as Nexus and Motive colour trajectories).
QColor LabelColor(int label_index);

// The colour of a provenance (capture-format.md 3): measured sources green to
// blue, inferred ones orange to red, missing dark.
QColor SourceColor(MarkerSource source);

// Centroids that became no labelled marker.
QColor UnusedCentroidColor();
// Centroids that formed an unlabelled 3-D point (a ghost reflection).
QColor GhostCentroidColor();
// The colour of frames flagged for review.
QColor FlaggedColor();

}  // namespace skeltrack::ui
