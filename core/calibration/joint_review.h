#pragma once

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/calibration/joint_centres.h"

namespace skeltrack {

// A reviewer's verdict on one joint's centre (Herda et al. 3.2 leave the
// check of each centre to the user; the studio's calibration inspection and
// `skeltrack calibrate --review` apply it).
enum class JointVerdict {
  kAccepted,  // the estimate stands as calibrated
  kRerun,     // re-estimated with the reviewer's joint-centre options
  kRejected,  // the functional estimate is dropped: the marker-midpoint
              // fallback, else the anthropometric table
};
std::string ToString(JointVerdict verdict);
std::optional<JointVerdict> JointVerdictFromString(std::string_view text);

// One joint's verdict; `options` are those of a re-run (kRerun only).
struct JointCentreReview {
  JointVerdict verdict = JointVerdict::kAccepted;
  JointCentreOptions options;
};
// By joint name.
using JointCentreReviews = std::map<std::string, JointCentreReview>;

// The per-joint options EstimateJointCentres runs with under `reviews`: a
// re-run joint's own; a rejected joint's `base` with a coverage bar no
// functional estimate reaches (180 deg), so it takes its fallback.
JointCentreOverrides JointCentreOverridesOf(const JointCentreReviews& reviews,
                                            const JointCentreOptions& base);

// Notes the verdicts in the estimates made with JointCentreOverridesOf: a
// re-run's note says so; a rejected joint's note says what replaced it, and
// a rejected estimate that stayed functional (no marker at the joint to fall
// back to) is dropped to kMissing (the anthropometric table). The root's
// centre (the hip midpoint) is not functional and stays, noted.
void NoteJointReviews(const JointCentreReviews& reviews,
                      std::vector<JointCentreEstimate>* estimates);

// MODEL.review.json, format "skeltrack-joint-review" version 1:
//   {"format": .., "version": 1, "model": "MODEL.json",
//    "joints": [{"joint": "l_knee", "verdict": "accepted" | "rerun" | "rejected",
//                "options": {"min_coverage_deg": .., "max_residual_mm": ..,
//                            "rigid_max_distance_range_mm": ..,
//                            "sphere_trim_mad_factor": ..}}]}
// "options" (a re-run's; fields left out keep the calibration's) is written
// for re-runs only; other fields of a joint entry (the studio's re-run
// summary under "rerun") are ignored when read.
nlohmann::json JointReviewsToJson(const JointCentreReviews& reviews,
                                  const std::string& model_file);
// Parses the text of a review file; `base` (the calibration's joint-centre
// options) fills the options a re-run leaves out and names the key joints a
// review may name. Throws InputError naming `file`, the line of a JSON syntax
// error, and the field (a JSON pointer such as /joints/2/verdict).
JointCentreReviews JointReviewsFromJson(const std::string& text, const std::string& file,
                                        const JointCentreOptions& base);
// Reads a review file; InputError on a missing or malformed one.
JointCentreReviews LoadJointReviews(const std::filesystem::path& path,
                                    const JointCentreOptions& base);

}  // namespace skeltrack
