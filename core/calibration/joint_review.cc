#include "core/calibration/joint_review.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/util/atomic_file.h"
#include "core/util/error.h"
#include "core/util/json.h"

namespace skeltrack {
namespace {

using nlohmann::json;

constexpr const char* kFormat = "skeltrack-joint-review";

// The option fields a review carries: name, and the field of JointCentreOptions.
struct OptionField {
  const char* name;
  double JointCentreOptions::*plain;     // or
  double CentreOfRotationOptions::*cor;  // or
  double RigidClusterOptions::*rigid;
  double& Of(JointCentreOptions& o) const {
    if (plain != nullptr) return o.*plain;
    if (cor != nullptr) return o.cor.*cor;
    return o.rigid.*rigid;
  }
};
const std::vector<OptionField>& OptionFields() {
  static const std::vector<OptionField> fields = {
      {"min_coverage_deg", &JointCentreOptions::min_coverage_deg, nullptr, nullptr},
      {"max_residual_mm", &JointCentreOptions::max_residual_mm, nullptr, nullptr},
      {"rigid_max_distance_range_mm", nullptr, nullptr,
       &RigidClusterOptions::max_distance_range_mm},
      {"sphere_trim_mad_factor", nullptr, &CentreOfRotationOptions::outlier_mad_factor,
       nullptr},
  };
  return fields;
}

[[noreturn]] void Fail(const std::string& file, const std::string& pointer,
                       const std::string& what) {
  throw InputError(file, 0, pointer, what);
}

}  // namespace

std::string ToString(JointVerdict verdict) {
  switch (verdict) {
    case JointVerdict::kAccepted:
      return "accepted";
    case JointVerdict::kRerun:
      return "rerun";
    case JointVerdict::kRejected:
      return "rejected";
  }
  return "accepted";
}

std::optional<JointVerdict> JointVerdictFromString(std::string_view text) {
  for (JointVerdict v :
       {JointVerdict::kAccepted, JointVerdict::kRerun, JointVerdict::kRejected}) {
    if (text == ToString(v)) return v;
  }
  return std::nullopt;
}

JointCentreOverrides JointCentreOverridesOf(const JointCentreReviews& reviews,
                                            const JointCentreOptions& base) {
  JointCentreOverrides out;
  for (const auto& [joint, review] : reviews) {
    if (review.verdict == JointVerdict::kRerun) {
      JointCentreOptions o = review.options;
      // The order and the joints are the calibration's; the reviewer's
      // coverage is the one that counts, bracketed joint or not.
      o.joints = base.joints;
      o.min_coverage_bracketed_deg = o.min_coverage_deg;
      out[joint] = std::move(o);
    } else if (review.verdict == JointVerdict::kRejected) {
      JointCentreOptions o = base;
      o.min_coverage_deg = 180.0;  // no functional estimate passes: the fallback
      out[joint] = std::move(o);
    }
  }
  return out;
}

void NoteJointReviews(const JointCentreReviews& reviews,
                      std::vector<JointCentreEstimate>* estimates) {
  for (JointCentreEstimate& e : *estimates) {
    const auto it = reviews.find(e.joint);
    if (it == reviews.end()) continue;
    const JointCentreReview& r = it->second;
    if (r.verdict == JointVerdict::kRerun) {
      e.note = fmt::format(
          "re-run by the reviewer (min coverage {:.1f} deg, max residual {:.1f} mm, "
          "rigid "
          "range {:.1f} mm){}{}",
          r.options.min_coverage_deg, r.options.max_residual_mm,
          r.options.rigid.max_distance_range_mm, e.note.empty() ? "" : ": ", e.note);
    } else if (r.verdict == JointVerdict::kRejected) {
      switch (e.method) {
        case JointCentreMethod::kMarkerMidpoint:
          e.note =
              "rejected by the reviewer; centre = midpoint of the markers at the joint";
          break;
        case JointCentreMethod::kHipMidpoint:
          e.note =
              "rejected by the reviewer, kept: the root's centre is the midpoint of the "
              "hip centres";
          break;
        case JointCentreMethod::kSphereFit:
        case JointCentreMethod::kMissing:
          e.method = JointCentreMethod::kMissing;
          e.position_in_world.assign(e.position_in_world.size(), std::nullopt);
          e.frames_valid = 0;
          e.note =
              "rejected by the reviewer; no marker-midpoint fallback: left to the "
              "anthropometric table";
          break;
      }
    }
  }
}

json JointReviewsToJson(const JointCentreReviews& reviews,
                        const std::string& model_file) {
  json joints = json::array();
  for (const auto& [joint, review] : reviews) {
    json entry = {{"joint", joint}, {"verdict", ToString(review.verdict)}};
    if (review.verdict == JointVerdict::kRerun) {
      json options = json::object();
      JointCentreOptions o = review.options;
      for (const OptionField& f : OptionFields()) options[f.name] = f.Of(o);
      entry["options"] = std::move(options);
    }
    joints.push_back(std::move(entry));
  }
  return {{"format", kFormat}, {"version", 1}, {"model", model_file}, {"joints", joints}};
}

JointCentreReviews JointReviewsFromJson(const std::string& text, const std::string& file,
                                        const JointCentreOptions& base) {
  const json doc = ParseJsonText(text, file);
  if (!doc.is_object()) Fail(file, "", "expected an object");
  if (doc.contains("format") &&
      (!doc["format"].is_string() || doc["format"].get<std::string>() != kFormat)) {
    Fail(file, "/format", fmt::format("expected \"{}\"", kFormat));
  }
  if (doc.contains("version") && doc["version"] != 1) {
    Fail(file, "/version", "unsupported version (1 expected)");
  }
  if (!doc.contains("joints")) Fail(file, "/joints", "missing");
  const json& joints = doc["joints"];
  if (!joints.is_array()) Fail(file, "/joints", "expected an array");
  JointCentreReviews out;
  for (size_t i = 0; i < joints.size(); ++i) {
    const std::string p = fmt::format("/joints/{}", i);
    const json& entry = joints[i];
    if (!entry.is_object()) Fail(file, p, "expected an object");
    if (!entry.contains("joint") || !entry["joint"].is_string()) {
      Fail(file, p + "/joint", "expected a joint name");
    }
    const std::string joint = entry["joint"].get<std::string>();
    if (std::find(base.joints.begin(), base.joints.end(), joint) == base.joints.end()) {
      Fail(file, p + "/joint",
           fmt::format("\"{}\" is not a joint the calibration estimates", joint));
    }
    if (out.count(joint) > 0)
      Fail(file, p + "/joint", "\"" + joint + "\" reviewed twice");
    if (!entry.contains("verdict") || !entry["verdict"].is_string()) {
      Fail(file, p + "/verdict", "expected \"accepted\", \"rerun\" or \"rejected\"");
    }
    const std::optional<JointVerdict> verdict =
        JointVerdictFromString(entry["verdict"].get<std::string>());
    if (!verdict) {
      Fail(file, p + "/verdict",
           fmt::format("\"{}\": expected \"accepted\", \"rerun\" or \"rejected\"",
                       entry["verdict"].get<std::string>()));
    }
    JointCentreReview review;
    review.verdict = *verdict;
    review.options = base;
    if (entry.contains("options")) {
      const json& options = entry["options"];
      if (!options.is_object()) Fail(file, p + "/options", "expected an object");
      for (auto it = options.begin(); it != options.end(); ++it) {
        const std::string field = p + "/options/" + it.key();
        const auto known =
            std::find_if(OptionFields().begin(), OptionFields().end(),
                         [&](const OptionField& f) { return it.key() == f.name; });
        if (known == OptionFields().end()) Fail(file, field, "unknown option");
        if (!it.value().is_number() || !std::isfinite(it.value().get<double>())) {
          Fail(file, field, "expected a number");
        }
        known->Of(review.options) = it.value().get<double>();
      }
      if (const std::string problem = review.options.Check(); !problem.empty()) {
        Fail(file, p + "/options", problem);
      }
    }
    out[joint] = std::move(review);
  }
  return out;
}

JointCentreReviews LoadJointReviews(const std::filesystem::path& path,
                                    const JointCentreOptions& base) {
  return JointReviewsFromJson(ReadFileToString(path), path.string(), base);
}

}  // namespace skeltrack
