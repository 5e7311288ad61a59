#pragma once

#include <string_view>

#include "core/tracking/track_controller.h"

namespace skeltrack {

// The steps of the no-skeleton loop (MakeBaselineSteps lists them in order).
// Each is usable on its own, so the skeleton-based loop can reuse them.

// 2-D tracking in every camera: links of f into f-1 (Herda 2.3). Count: links.
class Track2dStep : public TrackStep {
 public:
  std::string_view Name() const override { return "links_2d"; }
  int Run(TrackContext& context) override;
};

// Points built directly for the labels of f-1 whose centroids are linked into
// f in at least two cameras, re-projected to collect the others (Herda 2.3:
// "2-D tracking accelerates 3-D reconstruction"). Count: points built.
class LinkedReconstructionStep : public TrackStep {
 public:
  std::string_view Name() const override { return "from_2d_links"; }
  int Run(TrackContext& context) override;
};

// Points built near the 3-D tracking prediction of labels still without one,
// from the nearest free centroids of each camera (no global matching). They
// carry no identity hint: identification decides. Count: points built.
class PredictedReconstructionStep : public TrackStep {
 public:
  std::string_view Name() const override { return "from_prediction"; }
  int Run(TrackContext& context) override;
};

// Pairwise stereo matching of the free centroids, trinocular (Herda 2.2).
// Count: points made.
class TrinocularStep : public TrackStep {
 public:
  std::string_view Name() const override { return "trinocular"; }
  int Run(TrackContext& context) override;
};

// Binocular matching, only when the points are fewer than the markers worn
// (Herda 2.4 step 1) or a derived step's Wanted says so. Count: points made.
class BinocularStep : public TrackStep {
 public:
  std::string_view Name() const override { return "binocular"; }
  int Run(TrackContext& context) override;

 protected:
  // Whether the pass runs though the points are as many as the markers.
  virtual bool Wanted(const TrackContext&) const { return false; }
};

// Merges duplicate points (the same marker found twice). Count: merged away.
class MergeDuplicatesStep : public TrackStep {
 public:
  std::string_view Name() const override { return "merged"; }
  int Run(TrackContext& context) override;
};

// Frame 0 only: labels from the seed (capture-format.md 2); seeds with no
// point near go to the report. Count: labels attached.
class SeedStep : public TrackStep {
 public:
  std::string_view Name() const override { return "seeded"; }
  int Run(TrackContext& context) override;
};

// Identification by 3-D tracking (Herda 2.4 step 2), one of the two passes:
// pass 1 with the normal neighbourhood, pass 2 for still-unlinked markers
// with the neighbourhood expanded by second_pass_factor. Count: identified.
class IdentifyStep : public TrackStep {
 public:
  explicit IdentifyStep(int pass) : pass_(pass) {}
  std::string_view Name() const override {
    return pass_ == 1 ? "identified_pass1" : "identified_pass2";
  }
  int Run(TrackContext& context) override;

 private:
  int pass_;
};

}  // namespace skeltrack
