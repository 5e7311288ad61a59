#include "core/calibration/calibration_model.h"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/util/atomic_file.h"
#include "core/util/error.h"
#include "core/util/json.h"

namespace skeltrack {
namespace {

using nlohmann::json;

constexpr const char* kFormat = "skeltrack-model";

// Typed, checked access to a JSON document; errors name the file and the
// JSON pointer of the field.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const std::string& pointer, const std::string& what) const {
    throw InputError(file_, 0, pointer, what);
  }
  const json& Field(const json& object, const std::string& pointer,
                    const std::string& key) const {
    if (!object.is_object()) Fail(pointer, "expected an object");
    auto it = object.find(key);
    if (it == object.end()) Fail(pointer + "/" + key, "missing");
    return *it;
  }
  double Number(const json& value, const std::string& pointer) const {
    if (!value.is_number()) Fail(pointer, "expected a number");
    const double v = value.get<double>();
    if (!std::isfinite(v)) Fail(pointer, "not finite");
    return v;
  }
  double Number(const json& object, const std::string& pointer,
                const std::string& key) const {
    return Number(Field(object, pointer, key), pointer + "/" + key);
  }
  double OptionalNumber(const json& object, const std::string& pointer,
                        const std::string& key, double fallback) const {
    if (!object.contains(key)) return fallback;
    return Number(object, pointer, key);
  }
  int Integer(const json& object, const std::string& pointer,
              const std::string& key) const {
    const json& v = Field(object, pointer, key);
    if (!v.is_number_integer()) Fail(pointer + "/" + key, "expected an integer");
    return v.get<int>();
  }
  std::string String(const json& object, const std::string& pointer,
                     const std::string& key) const {
    const json& v = Field(object, pointer, key);
    if (!v.is_string()) Fail(pointer + "/" + key, "expected a string");
    return v.get<std::string>();
  }
  std::string OptionalString(const json& object, const std::string& pointer,
                             const std::string& key) const {
    if (!object.contains(key)) return "";
    return String(object, pointer, key);
  }
  const json& Array(const json& object, const std::string& pointer,
                    const std::string& key) const {
    const json& v = Field(object, pointer, key);
    if (!v.is_array()) Fail(pointer + "/" + key, "expected an array");
    return v;
  }
  std::vector<std::string> Strings(const json& object, const std::string& pointer,
                                   const std::string& key) const {
    std::vector<std::string> out;
    if (!object.contains(key)) return out;
    const json& v = Array(object, pointer, key);
    for (size_t i = 0; i < v.size(); ++i) {
      if (!v[i].is_string())
        Fail(fmt::format("{}/{}/{}", pointer, key, i), "expected a string");
      out.push_back(v[i].get<std::string>());
    }
    return out;
  }
  std::vector<double> Numbers(const json& object, const std::string& pointer,
                              const std::string& key) const {
    std::vector<double> out;
    if (!object.contains(key)) return out;
    const json& v = Array(object, pointer, key);
    for (size_t i = 0; i < v.size(); ++i) {
      out.push_back(Number(v[i], fmt::format("{}/{}/{}", pointer, key, i)));
    }
    return out;
  }

 private:
  std::string file_;
};

}  // namespace

int CalibrationModel::FindBone(const std::string& name) const {
  for (size_t i = 0; i < bone_names.size(); ++i) {
    if (bone_names[i] == name) return static_cast<int>(i);
  }
  return -1;
}

Eigen::VectorXd CalibrationModel::BoneLengths(const SkeletonDefinition& skeleton) const {
  Eigen::VectorXd out(skeleton.NumBones());
  for (int b = 0; b < skeleton.NumBones(); ++b) {
    const int i = FindBone(skeleton.bones()[b].name);
    if (i < 0) {
      throw InputError(source, 0, "/skeleton/bone_lengths_mm/" + skeleton.bones()[b].name,
                       "missing");
    }
    out(b) = bone_lengths_mm[i];
  }
  return out;
}

std::string ModelToJson(const SkeletonDefinition& skeleton,
                        const CalibrationModel& model) {
  json bones = json::object();
  for (size_t i = 0; i < model.bone_names.size(); ++i) {
    bones[model.bone_names[i]] = model.bone_lengths_mm[i];
  }
  json marker_stats = json::array();
  for (const MarkerStatistics& m : model.marker_statistics) {
    marker_stats.push_back({
        {"label", m.label},
        {"distance_quantiles_mm", m.distance_quantiles_mm},
        {"histogram",
         {{"min_mm", m.histogram_min_mm},
          {"bin_mm", m.histogram_bin_mm},
          {"counts", m.histogram_counts}}},
        {"frames", m.frames},
        {"fit_residual_rms_mm", m.fit_residual_rms_mm},
    });
  }
  json joints = json::array();
  for (const JointStatistics& j : model.joints) {
    joints.push_back({
        {"joint", j.joint},
        {"method", j.method},
        {"note", j.note},
        {"residual_mm", j.residual_mm},
        {"coverage_deg", j.coverage_deg},
        {"weak_direction", j.weak_direction},
        {"frames_used", j.frames_used},
        {"parent_rigidity_mm", j.parent_rigidity_mm},
        {"parent_markers", j.parent_markers},
        {"child_markers", j.child_markers},
        {"skeleton_fit_rms_mm", j.skeleton_fit_rms_mm},
    });
    if (!j.review.empty()) joints.back()["review"] = j.review;
  }
  json sets = json::array();
  for (const MarkerSetStatistics& s : model.marker_sets) {
    sets.push_back({{"name", s.name},
                    {"markers", s.markers},
                    {"rigidity_mm", s.rigidity_mm},
                    {"max_distance_std_mm", s.max_distance_std_mm}});
  }
  json pairs = json::array();
  for (const MarkerPairStatistics& q : model.marker_pairs) {
    pairs.push_back({{"a", q.a},
                     {"b", q.b},
                     {"distance_mm", q.distance_mm},
                     {"spread_mm", q.spread_mm},
                     {"range_mm", q.range_mm},
                     {"frames", q.frames}});
  }
  json bone_stats = json::array();
  for (const BoneStatistics& b : model.bones) {
    bone_stats.push_back({{"name", b.name},
                          {"fitted_mm", b.fitted_mm},
                          {"initial_mm", b.initial_mm},
                          {"prior_mm", b.prior_mm},
                          {"source", b.source}});
  }
  std::vector<double> quantile_levels(std::begin(kDistanceQuantiles),
                                      std::end(kDistanceQuantiles));
  const json doc = {
      {"format", kFormat},
      {"version", model.version},
      {"skeleton",
       {{"definition", model.skeleton_name},
        {"height_mm", model.height_mm},
        {"bone_lengths_mm", bones}}},
      {"markers", MarkerModelToJson(skeleton, model.marker_model)},
      {"marker_pairs", pairs},
      {"statistics",
       {{"joints", joints},
        {"markers", marker_stats},
        {"marker_sets", sets},
        {"bones", bone_stats},
        {"distance_quantile_levels", quantile_levels},
        {"fit",
         {{"marker_rms_mm", model.marker_rms_mm},
          {"marker_median_mm", model.marker_median_mm},
          {"marker_p95_mm", model.marker_p95_mm},
          {"fitted_frames", model.fitted_frames}}},
        {"unattached_markers", model.unattached_markers}}},
      {"source",
       {{"input", model.source},
        {"frames", model.source_frames},
        {"frame_rate_hz", model.frame_rate_hz}}},
  };
  return doc.dump(2) + "\n";
}

CalibrationModel ModelFromJson(const SkeletonDefinition& skeleton,
                               const std::string& text, const std::string& file) {
  const json doc = ParseJsonText(text, file);
  const Reader r(file);
  CalibrationModel model;
  if (r.String(doc, "", "format") != kFormat) {
    r.Fail("/format", fmt::format("expected \"{}\"", kFormat));
  }
  model.version = r.Integer(doc, "", "version");
  if (model.version != 1)
    r.Fail("/version", fmt::format("unsupported version {}", model.version));

  const json& skeleton_json = r.Field(doc, "", "skeleton");
  model.skeleton_name = r.String(skeleton_json, "/skeleton", "definition");
  if (model.skeleton_name != skeleton.name()) {
    r.Fail("/skeleton/definition", fmt::format("model is for skeleton \"{}\", not \"{}\"",
                                               model.skeleton_name, skeleton.name()));
  }
  model.height_mm = r.OptionalNumber(skeleton_json, "/skeleton", "height_mm", 0.0);
  const json& bones = r.Field(skeleton_json, "/skeleton", "bone_lengths_mm");
  if (!bones.is_object()) r.Fail("/skeleton/bone_lengths_mm", "expected an object");
  for (auto it = bones.begin(); it != bones.end(); ++it) {
    const std::string pointer = "/skeleton/bone_lengths_mm/" + it.key();
    const double length = r.Number(it.value(), pointer);
    if (!(length > 0.0)) r.Fail(pointer, "bone length must be positive");
    model.bone_names.push_back(it.key());
    model.bone_lengths_mm.push_back(length);
  }

  model.marker_model = MarkerModelFromJson(skeleton, r.Array(doc, "", "markers"), file);
  for (int b = 0; b < skeleton.NumBones(); ++b) {
    if (model.FindBone(skeleton.bones()[b].name) < 0) {
      r.Fail("/skeleton/bone_lengths_mm/" + skeleton.bones()[b].name, "missing");
    }
  }

  if (doc.contains("marker_pairs")) {
    const json& pairs = r.Array(doc, "", "marker_pairs");
    for (size_t i = 0; i < pairs.size(); ++i) {
      const std::string p = fmt::format("/marker_pairs/{}", i);
      MarkerPairStatistics q;
      q.a = r.String(pairs[i], p, "a");
      q.b = r.String(pairs[i], p, "b");
      q.distance_mm = r.Number(pairs[i], p, "distance_mm");
      q.spread_mm = r.Number(pairs[i], p, "spread_mm");
      if (!(q.distance_mm >= 0.0) || !(q.spread_mm >= 0.0))
        r.Fail(p, "distance_mm and spread_mm must be finite and >= 0");
      q.range_mm = r.OptionalNumber(pairs[i], p, "range_mm", 0.0);
      q.frames = static_cast<int>(r.OptionalNumber(pairs[i], p, "frames", 0.0));
      model.marker_pairs.push_back(std::move(q));
    }
  }
  if (doc.contains("statistics")) {
    const json& s = r.Field(doc, "", "statistics");
    if (s.contains("joints")) {
      const json& joints = r.Array(s, "/statistics", "joints");
      for (size_t i = 0; i < joints.size(); ++i) {
        const std::string p = fmt::format("/statistics/joints/{}", i);
        const json& j = joints[i];
        JointStatistics js;
        js.joint = r.String(j, p, "joint");
        js.method = r.String(j, p, "method");
        js.note = r.OptionalString(j, p, "note");
        js.residual_mm = r.OptionalNumber(j, p, "residual_mm", 0.0);
        js.coverage_deg = r.OptionalNumber(j, p, "coverage_deg", 0.0);
        js.weak_direction = j.value("weak_direction", false);
        js.frames_used = static_cast<int>(r.OptionalNumber(j, p, "frames_used", 0.0));
        js.parent_rigidity_mm = r.OptionalNumber(j, p, "parent_rigidity_mm", 0.0);
        js.parent_markers = r.Strings(j, p, "parent_markers");
        js.child_markers = r.Strings(j, p, "child_markers");
        js.skeleton_fit_rms_mm = r.OptionalNumber(j, p, "skeleton_fit_rms_mm", 0.0);
        js.review = r.OptionalString(j, p, "review");
        model.joints.push_back(std::move(js));
      }
    }
    if (s.contains("markers")) {
      const json& markers = r.Array(s, "/statistics", "markers");
      for (size_t i = 0; i < markers.size(); ++i) {
        const std::string p = fmt::format("/statistics/markers/{}", i);
        const json& m = markers[i];
        MarkerStatistics e;
        e.label = r.String(m, p, "label");
        e.distance_quantiles_mm = r.Numbers(m, p, "distance_quantiles_mm");
        if (m.contains("histogram")) {
          const json& h = r.Field(m, p, "histogram");
          e.histogram_min_mm = r.Number(h, p + "/histogram", "min_mm");
          e.histogram_bin_mm = r.Number(h, p + "/histogram", "bin_mm");
          if (!(e.histogram_bin_mm > 0.0))
            r.Fail(p + "/histogram/bin_mm", "must be positive");
          for (double c : r.Numbers(h, p + "/histogram", "counts")) {
            if (c < 0.0 || c != std::floor(c)) {
              r.Fail(p + "/histogram/counts", "expected non-negative integers");
            }
            e.histogram_counts.push_back(static_cast<int>(c));
          }
        }
        e.frames = static_cast<int>(r.OptionalNumber(m, p, "frames", 0.0));
        e.fit_residual_rms_mm = r.OptionalNumber(m, p, "fit_residual_rms_mm", 0.0);
        model.marker_statistics.push_back(std::move(e));
      }
    }
    if (s.contains("marker_sets")) {
      const json& sets = r.Array(s, "/statistics", "marker_sets");
      for (size_t i = 0; i < sets.size(); ++i) {
        const std::string p = fmt::format("/statistics/marker_sets/{}", i);
        MarkerSetStatistics ms;
        ms.name = r.String(sets[i], p, "name");
        ms.markers = r.Strings(sets[i], p, "markers");
        ms.rigidity_mm = r.Number(sets[i], p, "rigidity_mm");
        ms.max_distance_std_mm = r.OptionalNumber(sets[i], p, "max_distance_std_mm", 0.0);
        model.marker_sets.push_back(std::move(ms));
      }
    }
    if (s.contains("bones")) {
      const json& b = r.Array(s, "/statistics", "bones");
      for (size_t i = 0; i < b.size(); ++i) {
        const std::string p = fmt::format("/statistics/bones/{}", i);
        BoneStatistics bs;
        bs.name = r.String(b[i], p, "name");
        bs.fitted_mm = r.Number(b[i], p, "fitted_mm");
        bs.initial_mm = r.OptionalNumber(b[i], p, "initial_mm", 0.0);
        bs.prior_mm = r.OptionalNumber(b[i], p, "prior_mm", 0.0);
        bs.source = r.OptionalString(b[i], p, "source");
        model.bones.push_back(std::move(bs));
      }
    }
    if (s.contains("fit")) {
      const json& f = r.Field(s, "/statistics", "fit");
      model.marker_rms_mm = r.OptionalNumber(f, "/statistics/fit", "marker_rms_mm", 0.0);
      model.marker_median_mm =
          r.OptionalNumber(f, "/statistics/fit", "marker_median_mm", 0.0);
      model.marker_p95_mm = r.OptionalNumber(f, "/statistics/fit", "marker_p95_mm", 0.0);
      model.fitted_frames =
          static_cast<int>(r.OptionalNumber(f, "/statistics/fit", "fitted_frames", 0.0));
    }
    model.unattached_markers = r.Strings(s, "/statistics", "unattached_markers");
  }
  if (doc.contains("source")) {
    const json& src = r.Field(doc, "", "source");
    model.source = r.OptionalString(src, "/source", "input");
    model.source_frames =
        static_cast<int>(r.OptionalNumber(src, "/source", "frames", 0.0));
    model.frame_rate_hz = r.OptionalNumber(src, "/source", "frame_rate_hz", 0.0);
  }
  return model;
}

void SaveModel(const std::filesystem::path& path, const SkeletonDefinition& skeleton,
               const CalibrationModel& model) {
  WriteFileAtomically(path, ModelToJson(skeleton, model));
}

CalibrationModel LoadModel(const std::filesystem::path& path,
                           const SkeletonDefinition& skeleton) {
  return ModelFromJson(skeleton, ReadFileToString(path), path.string());
}

}  // namespace skeltrack
