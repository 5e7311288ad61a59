#include "core/pipeline/edits.h"

#include <fmt/format.h>

#include <algorithm>
#include <limits>

#include "core/util/error.h"

namespace skeltrack {
namespace {

struct Range {
  int first = 0;
  int last = -1;  // inclusive
};

Range ResolveRange(const TrackResult& result, const TrackEdit& edit) {
  const int last_frame = result.num_frames - 1;
  Range range{std::max(0, edit.first_frame),
              edit.last_frame < 0 ? last_frame : std::min(edit.last_frame, last_frame)};
  if (edit.first_frame < 0 || edit.first_frame > last_frame || range.last < range.first) {
    throw InputError("", 0, "first_frame",
                     fmt::format("edit range {}..{} is outside the trial's frames 0..{}",
                                 edit.first_frame, edit.last_frame, last_frame));
  }
  return range;
}

int RequireLabel(const TrackResult& result, const std::string& label, const char* field) {
  const int index = result.FindLabel(label);
  if (index < 0) {
    throw InputError("", 0, field, fmt::format("unknown label '{}'", label));
  }
  return index;
}

bool Present(const LabelledPoint& p) { return p.source != MarkerSource::kMissing; }

void MarkEdited(LabelledPoint* p) {
  if (Present(*p)) p->source = MarkerSource::kEdited;
  p->flagged = false;
}

// Velocity (mm/frame) at a measured frame `f` of `label`, from its neighbour
// on the side away from the gap (`away` = -1 before a gap, +1 after one), or
// zero when that neighbour is missing.
Eigen::Vector3d EndVelocity(const TrackResult& result, int label, int f, int away) {
  const int g = f + away;
  if (g < 0 || g >= result.num_frames || !Present(result.At(g, label))) {
    return Eigen::Vector3d::Zero();
  }
  return (result.At(f, label).position_mm - result.At(g, label).position_mm) * -away;
}

// Fills missing frames gap_first..gap_last of `label` between measured frames
// gap_first-1 and gap_last+1 (cubic Hermite).
void FillOneGap(int label, int gap_first, int gap_last, TrackResult* result) {
  const int a = gap_first - 1;
  const int b = gap_last + 1;
  const double span = b - a;
  const Eigen::Vector3d p0 = result->At(a, label).position_mm;
  const Eigen::Vector3d p1 = result->At(b, label).position_mm;
  // Hermite tangents in units of the whole span.
  const Eigen::Vector3d m0 = EndVelocity(*result, label, a, -1) * span;
  const Eigen::Vector3d m1 = EndVelocity(*result, label, b, +1) * span;
  for (int f = gap_first; f <= gap_last; ++f) {
    const double t = (f - a) / span;
    const double t2 = t * t;
    const double t3 = t2 * t;
    LabelledPoint& p = result->At(f, label);
    p = LabelledPoint{};
    p.position_mm = (2 * t3 - 3 * t2 + 1) * p0 + (t3 - 2 * t2 + t) * m0 +
                    (-2 * t3 + 3 * t2) * p1 + (t3 - t2) * m1;
    p.source = MarkerSource::kEdited;
  }
}

}  // namespace

std::string_view ToString(EditKind kind) {
  switch (kind) {
    case EditKind::kRelabel:
      return "relabel";
    case EditKind::kSwap:
      return "swap";
    case EditKind::kUnlabel:
      return "unlabel";
    case EditKind::kFillGap:
      return "fill_gap";
    case EditKind::kConfirm:
      return "confirm";
    case EditKind::kFillPredicted:
      return "fill_predicted";
  }
  return "confirm";
}

std::optional<EditKind> EditKindFromString(std::string_view text) {
  for (EditKind kind :
       {EditKind::kRelabel, EditKind::kSwap, EditKind::kUnlabel, EditKind::kFillGap,
        EditKind::kConfirm, EditKind::kFillPredicted}) {
    if (ToString(kind) == text) return kind;
  }
  return std::nullopt;
}

std::string Describe(const TrackEdit& edit) {
  const std::string range =
      edit.last_frame < 0
          ? fmt::format("from frame {} on", edit.first_frame)
          : fmt::format("in frames {}..{}", edit.first_frame, edit.last_frame);
  switch (edit.kind) {
    case EditKind::kRelabel:
      return fmt::format("relabel {} as {} {}", edit.label, edit.other_label, range);
    case EditKind::kSwap:
      return fmt::format("swap {} and {} {}", edit.label, edit.other_label, range);
    case EditKind::kUnlabel:
      return fmt::format("unlabel {} {}", edit.label, range);
    case EditKind::kFillGap:
      return fmt::format("fill gaps of {} {}", edit.label, range);
    case EditKind::kConfirm:
      return fmt::format("confirm {} {}", edit.label, range);
    case EditKind::kFillPredicted:
      return fmt::format("fill gaps of {} {} by the skeleton prediction{}", edit.label,
                         range, edit.note.empty() ? "" : " (" + edit.note + ")");
  }
  return {};
}

EditFootprint FootprintOf(const TrackResult& result, const TrackEdit& edit) {
  const Range range = ResolveRange(result, edit);
  EditFootprint footprint{
      range.first, range.last, {RequireLabel(result, edit.label, "label")}};
  if (edit.kind == EditKind::kRelabel || edit.kind == EditKind::kSwap) {
    const int other = RequireLabel(result, edit.other_label, "other_label");
    if (other == footprint.labels.front()) {
      throw InputError(
          "", 0, "other_label",
          fmt::format("'{}' cannot be {} with itself", edit.label,
                      edit.kind == EditKind::kSwap ? "swapped" : "relabelled"));
    }
    footprint.labels.push_back(other);
  }
  return footprint;
}

void ApplyEdit(const TrackEdit& edit, TrackResult* result) {
  const EditFootprint footprint = FootprintOf(*result, edit);
  const int label = footprint.labels.front();
  switch (edit.kind) {
    case EditKind::kRelabel: {
      const int target = footprint.labels[1];
      for (int f = footprint.first_frame; f <= footprint.last_frame; ++f) {
        LabelledPoint& from = result->At(f, label);
        if (!Present(from)) continue;
        LabelledPoint& to = result->At(f, target);
        to = from;
        MarkEdited(&to);
        from = LabelledPoint{};
      }
      break;
    }
    case EditKind::kSwap: {
      const int other = footprint.labels[1];
      for (int f = footprint.first_frame; f <= footprint.last_frame; ++f) {
        LabelledPoint& a = result->At(f, label);
        LabelledPoint& b = result->At(f, other);
        if (!Present(a) && !Present(b)) continue;
        std::swap(a, b);
        MarkEdited(&a);
        MarkEdited(&b);
      }
      break;
    }
    case EditKind::kUnlabel:
      for (int f = footprint.first_frame; f <= footprint.last_frame; ++f) {
        result->At(f, label) = LabelledPoint{};
      }
      break;
    case EditKind::kFillGap: {
      int f = footprint.first_frame;
      while (f <= footprint.last_frame) {
        if (Present(result->At(f, label))) {
          ++f;
          continue;
        }
        int end = f;
        while (end + 1 < result->num_frames && !Present(result->At(end + 1, label)))
          ++end;
        const bool bounded = f > 0 && end + 1 < result->num_frames;
        if (bounded && end <= footprint.last_frame) FillOneGap(label, f, end, result);
        f = end + 1;
      }
      break;
    }
    case EditKind::kConfirm:
      for (int f = footprint.first_frame; f <= footprint.last_frame; ++f) {
        result->At(f, label).flagged = false;
      }
      break;
    case EditKind::kFillPredicted: {
      const size_t expected = footprint.last_frame - footprint.first_frame + 1;
      if (edit.positions_mm.size() != expected) {
        throw InputError("", 0, "positions_mm",
                         fmt::format("{} positions for the {} frames of the range",
                                     edit.positions_mm.size(), expected));
      }
      for (int f = footprint.first_frame; f <= footprint.last_frame; ++f) {
        const Eigen::Vector3d& position = edit.positions_mm[f - footprint.first_frame];
        LabelledPoint& p = result->At(f, label);
        if (Present(p) || !position.allFinite()) continue;
        p = LabelledPoint{};
        p.position_mm = position;
        p.source = MarkerSource::kEdited;
      }
      break;
    }
  }
}

PointPatch CapturePatch(const TrackResult& result, const EditFootprint& footprint) {
  PointPatch patch;
  patch.footprint = footprint;
  for (int f = footprint.first_frame; f <= footprint.last_frame; ++f) {
    for (int l : footprint.labels) patch.points.push_back(result.At(f, l));
  }
  return patch;
}

void RestorePatch(const PointPatch& patch, TrackResult* result) {
  size_t i = 0;
  for (int f = patch.footprint.first_frame; f <= patch.footprint.last_frame; ++f) {
    for (int l : patch.footprint.labels) result->At(f, l) = patch.points[i++];
  }
}

TrackResult ReplayEdits(const TrackResult& base, const std::vector<TrackEdit>& edits) {
  TrackResult result = base;
  for (const TrackEdit& edit : edits) ApplyEdit(edit, &result);
  return result;
}

nlohmann::json EditToJson(const TrackEdit& edit) {
  nlohmann::json json = {{"kind", std::string(ToString(edit.kind))},
                         {"label", edit.label},
                         {"first_frame", edit.first_frame},
                         {"last_frame", edit.last_frame}};
  if (edit.kind == EditKind::kRelabel || edit.kind == EditKind::kSwap) {
    json["other_label"] = edit.other_label;
  }
  if (edit.kind == EditKind::kFillPredicted) {
    nlohmann::json positions = nlohmann::json::array();
    for (const Eigen::Vector3d& p : edit.positions_mm) {
      if (p.allFinite()) {
        positions.push_back({p.x(), p.y(), p.z()});
      } else {
        positions.push_back(nullptr);
      }
    }
    json["positions_mm"] = std::move(positions);
  }
  if (!edit.note.empty()) json["note"] = edit.note;
  return json;
}

TrackEdit EditFromJson(const nlohmann::json& json, const std::string& file,
                       const std::string& field_prefix) {
  auto fail = [&](const std::string& field, const std::string& what) {
    throw InputError(file, 0, field_prefix + "." + field, what);
  };
  if (!json.is_object()) throw InputError(file, 0, field_prefix, "expected an object");
  TrackEdit edit;
  auto text = [&](const char* key, bool required) -> std::string {
    const auto it = json.find(key);
    if (it == json.end()) {
      if (required) fail(key, "missing");
      return {};
    }
    if (!it->is_string()) fail(key, "expected a string");
    return it->get<std::string>();
  };
  auto integer = [&](const char* key, int fallback) -> int {
    const auto it = json.find(key);
    if (it == json.end()) return fallback;
    if (!it->is_number_integer()) fail(key, "expected an integer");
    const long long v = it->get<long long>();
    if (v < -1 || v > std::numeric_limits<int>::max()) fail(key, "out of range");
    return static_cast<int>(v);
  };
  const std::string kind = text("kind", true);
  const auto parsed = EditKindFromString(kind);
  if (!parsed) fail("kind", "unknown edit kind '" + kind + "'");
  edit.kind = *parsed;
  edit.label = text("label", true);
  if (edit.kind == EditKind::kRelabel || edit.kind == EditKind::kSwap) {
    edit.other_label = text("other_label", true);
  }
  edit.first_frame = integer("first_frame", 0);
  if (edit.first_frame < 0) fail("first_frame", "negative");
  edit.last_frame = integer("last_frame", -1);
  edit.note = text("note", false);
  if (edit.kind == EditKind::kFillPredicted) {
    const auto it = json.find("positions_mm");
    if (it == json.end() || !it->is_array()) fail("positions_mm", "expected an array");
    for (size_t i = 0; i < it->size(); ++i) {
      const nlohmann::json& p = (*it)[i];
      const std::string field = fmt::format("positions_mm[{}]", i);
      if (p.is_null()) {
        edit.positions_mm.push_back(
            Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
        continue;
      }
      if (!p.is_array() || p.size() != 3 || !p[0].is_number() || !p[1].is_number() ||
          !p[2].is_number()) {
        fail(field, "expected [x, y, z] or null");
      }
      edit.positions_mm.emplace_back(p[0].get<double>(), p[1].get<double>(),
                                     p[2].get<double>());
    }
  }
  return edit;
}

}  // namespace skeltrack
