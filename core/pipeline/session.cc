#include "core/pipeline/session.h"

#include <nlohmann/json.hpp>

#include "core/util/atomic_file.h"
#include "core/util/error.h"
#include "core/util/json.h"

namespace skeltrack {
namespace {

namespace fs = std::filesystem;

constexpr const char* kFormat = "skeltrack-session";
constexpr int kVersion = 1;

// Relative to `base` when `path` lies below it or beside it (one level up),
// so that a session folder moved with its capture still opens.
std::string StoredPath(const fs::path& path, const fs::path& base) {
  if (path.empty()) return {};
  const fs::path absolute = fs::absolute(path).lexically_normal();
  const fs::path relative =
      absolute.lexically_relative(fs::absolute(base).lexically_normal());
  if (!relative.empty()) {
    auto it = relative.begin();
    int ups = 0;
    for (; it != relative.end() && *it == ".."; ++it) ++ups;
    if (ups <= 1) return relative.generic_string();
  }
  return absolute.generic_string();
}

fs::path LoadedPath(const nlohmann::json& json, const char* key, const fs::path& base,
                    const std::string& file) {
  const auto it = json.find(key);
  if (it == json.end() || it->is_null()) return {};
  if (!it->is_string()) throw InputError(file, 0, key, "expected a string path");
  const std::string text = it->get<std::string>();
  if (text.empty()) return {};
  const fs::path path(text);
  return (path.is_absolute() ? path : base / path).lexically_normal();
}

}  // namespace

fs::path SessionFile(const fs::path& path) {
  if (path.extension() == ".json") return path;
  return path / "session.json";
}

Session LoadSession(const fs::path& path) {
  const fs::path file = SessionFile(path);
  const std::string name = file.string();
  const std::string text = ReadFileToString(file);
  const nlohmann::json json = ParseJsonText(text, name);
  if (!json.is_object()) throw InputError(name, 0, "", "expected a JSON object");
  if (json.value("format", std::string()) != kFormat) {
    throw InputError(name, 0, "format", std::string("expected \"") + kFormat + "\"");
  }
  if (!json.contains("version") || !json["version"].is_number_integer() ||
      json["version"].get<int>() != kVersion) {
    throw InputError(name, 0, "version", "unsupported session version (expected 1)");
  }
  const fs::path base = fs::absolute(file).parent_path();
  Session session;
  session.capture_dir = LoadedPath(json, "capture", base, name);
  if (session.capture_dir.empty()) throw InputError(name, 0, "capture", "missing");
  session.result_dir = LoadedPath(json, "result", base, name);
  session.marker_set = LoadedPath(json, "markerset", base, name);
  session.model = LoadedPath(json, "model", base, name);
  if (json.contains("frame")) {
    if (!json["frame"].is_number_integer() || json["frame"].get<long long>() < 0) {
      throw InputError(name, 0, "frame", "expected a non-negative integer");
    }
    session.frame = json["frame"].get<int>();
  }
  if (json.contains("edits")) {
    const nlohmann::json& edits = json["edits"];
    if (!edits.is_array()) throw InputError(name, 0, "edits", "expected an array");
    for (size_t i = 0; i < edits.size(); ++i) {
      session.edits.push_back(
          EditFromJson(edits[i], name, "edits[" + std::to_string(i) + "]"));
    }
  }
  return session;
}

void SaveSession(const fs::path& path, const Session& session) {
  const fs::path file = SessionFile(path);
  const fs::path base = fs::absolute(file).parent_path();
  nlohmann::json json = {{"format", kFormat},
                         {"version", kVersion},
                         {"capture", StoredPath(session.capture_dir, base)},
                         {"result", StoredPath(session.result_dir, base)},
                         {"markerset", StoredPath(session.marker_set, base)},
                         {"model", StoredPath(session.model, base)},
                         {"frame", session.frame},
                         {"edits", nlohmann::json::array()}};
  for (const TrackEdit& edit : session.edits) json["edits"].push_back(EditToJson(edit));
  std::error_code ec;
  fs::create_directories(base, ec);
  WriteFileAtomically(file, json.dump(2) + "\n");
}

}  // namespace skeltrack
