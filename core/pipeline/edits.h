#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/io/track_result.h"

namespace skeltrack {

// The review edits a person makes to a track result (the studio's Edit menu;
// the operations Vicon Nexus and OptiTrack Motive offer in their trajectory
// editors). Each is a pure function of the result, so an edit log replays to
// the same result.
enum class EditKind {
  kRelabel,  // `label`'s points in the range move to `other_label`
  kSwap,     // `label` and `other_label` exchange points in the range
  kUnlabel,  // `label` becomes missing in the range (a ghost was labelled)
  kFillGap,  // gaps of `label` inside the range filled by a cubic spline
  kConfirm,  // `label`'s doubtful frames in the range confirmed (flag cleared)
  // `label`'s missing frames in the range take the given `positions_mm` (the
  // skeleton prediction the studio computed: re-run over the gap, or from the
  // run's fitted postures; `note` says which), so the log replays without
  // the model.
  kFillPredicted,
};
std::string_view ToString(EditKind kind);
std::optional<EditKind> EditKindFromString(std::string_view text);

// One edit. Frames are inclusive; last_frame = -1 means through the last frame.
struct TrackEdit {
  EditKind kind = EditKind::kConfirm;
  std::string label;
  std::string other_label;  // kRelabel: the new label; kSwap: the other one
  int first_frame = 0;
  int last_frame = -1;
  // kFillPredicted: one position per frame of the range (first .. last), mm;
  // a NaN position leaves its frame as it is.
  std::vector<Eigen::Vector3d> positions_mm;
  // How the edit was made (kFillPredicted: which prediction), for the edit
  // log and the undo history; "" for none.
  std::string note;

  bool operator==(const TrackEdit& other) const = default;
};

// A short human-readable description ("swap LKNE and RKNE from frame 120 on").
std::string Describe(const TrackEdit& edit);

// Applies an edit in place. Points a person placed or re-assigned get source
// `edited` (capture-format.md 3) and lose their flag. A relabel overwrites the
// target label's points in the range. Fill gap interpolates each run of missing
// frames that lies inside the range and has measured frames on both sides,
// with a cubic Hermite spline whose end tangents are the neighbouring
// velocities (Catmull-Rom style); runs touching the trial's ends stay missing.
// Throws InputError (field "label"/"other_label"/"first_frame") on an unknown
// label or an empty range.
void ApplyEdit(const TrackEdit& edit, TrackResult* result);

// The frames and labels an edit can change, for undo.
struct EditFootprint {
  int first_frame = 0;
  int last_frame = -1;  // inclusive
  std::vector<int> labels;
};
EditFootprint FootprintOf(const TrackResult& result, const TrackEdit& edit);

// A copy of a result's points in a footprint: restoring it undoes the edit.
struct PointPatch {
  EditFootprint footprint;
  std::vector<LabelledPoint> points;  // [(frame - first) * labels.size() + i]
};
PointPatch CapturePatch(const TrackResult& result, const EditFootprint& footprint);
void RestorePatch(const PointPatch& patch, TrackResult* result);

// The result after a sequence of edits (an edit log replayed).
TrackResult ReplayEdits(const TrackResult& base, const std::vector<TrackEdit>& edits);

// JSON form of an edit: {"kind": "swap", "label": .., "other_label": ..,
// "first_frame": .., "last_frame": .. [, "note": ..]}. EditFromJson throws InputError
// naming `file` and the field (e.g. "edits[3].kind").
nlohmann::json EditToJson(const TrackEdit& edit);
TrackEdit EditFromJson(const nlohmann::json& json, const std::string& file,
                       const std::string& field_prefix);

}  // namespace skeltrack
