#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/pipeline/edits.h"

namespace skeltrack {

// A review session: the capture, the track output it reviews, and the edit
// log made on it. The track output itself is never rewritten; reopening a
// session replays the log on it, so a crash loses nothing that was logged.
// session.json: {"format": "skeltrack-session", "version": 1, "capture": ..,
// "result": .., "markerset": .., "model": .., "frame": .., "edits": [..]};
// paths are stored relative to the session file's folder when they are below
// it or beside it.
struct Session {
  std::filesystem::path capture_dir;
  std::filesystem::path result_dir;  // empty: no result yet
  std::filesystem::path marker_set;  // optional
  std::filesystem::path model;       // optional MODEL.json
  int frame = 0;                     // where the reviewer was
  std::vector<TrackEdit> edits;
};

// The session file of `path`: `path` itself for a .json file, else
// path/session.json.
std::filesystem::path SessionFile(const std::filesystem::path& path);

// Reads a session; paths come back absolute. Throws InputError naming the
// file and field.
Session LoadSession(const std::filesystem::path& path);

// Writes a session atomically (temp file + rename: core/util/atomic_file.h).
void SaveSession(const std::filesystem::path& path, const Session& session);

}  // namespace skeltrack
