#pragma once

#include <fmt/format.h>

#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace skeltrack {

// A description of the fields of one stage's Options struct, so that the CLI,
// config files and the studio's option panels all read the same list (name,
// meaning, unit, range, default) instead of repeating it.
//
//   const OptionRegistry<TrackerOptions>& TrackerOptions::Registry() {
//     static const OptionRegistry<TrackerOptions> r{{
//       {"search-radius", "3-D search radius around the prediction", "mm",
//        &TrackerOptions::search_radius_mm, 0.1, 1000.0},
//     }};
//     return r;
//   }
template <typename Options>
struct OptionRegistry {
  using Member = std::variant<double Options::*, int Options::*, bool Options::*>;
  struct Field {
    std::string name;  // kebab-case, used as --name on the command line
    std::string help;  // one sentence: meaning
    std::string unit;  // "mm", "px", "frames", "" for none
    Member member;
    double min = 0.0;  // valid range (ignored for bool)
    double max = 0.0;
  };
  std::vector<Field> fields;

  // Checks every numeric field against its range; returns "" when valid,
  // otherwise a readable message naming the first bad field.
  std::string Check(const Options& options) const {
    for (const Field& f : fields) {
      double v = 0.0;
      if (auto* d = std::get_if<double Options::*>(&f.member)) {
        v = options.*(*d);
      } else if (auto* i = std::get_if<int Options::*>(&f.member)) {
        v = options.*(*i);
      } else {
        continue;
      }
      if (!(v >= f.min && v <= f.max)) {
        return f.name + " = " + std::to_string(v) + " is outside [" +
               std::to_string(f.min) + ", " + std::to_string(f.max) + "]" +
               (f.unit.empty() ? "" : " " + f.unit);
      }
    }
    return "";
  }
};

// Appends "name" -> "value unit" for every field of `registry`, as the
// settings section of a run's report.
template <typename Options>
void AppendSettings(const OptionRegistry<Options>& registry, const Options& options,
                    std::vector<std::pair<std::string, std::string>>* settings) {
  for (const auto& field : registry.fields) {
    std::string value;
    if (auto* d = std::get_if<double Options::*>(&field.member)) {
      value = fmt::format("{}", options.*(*d));
    } else if (auto* i = std::get_if<int Options::*>(&field.member)) {
      value = fmt::format("{}", options.*(*i));
    } else if (auto* b = std::get_if<bool Options::*>(&field.member)) {
      value = options.*(*b) ? "true" : "false";
    }
    settings->emplace_back(field.name,
                           value + (field.unit.empty() ? "" : " " + field.unit));
  }
}

}  // namespace skeltrack
