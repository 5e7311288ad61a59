#pragma once

#include <QUndoCommand>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/io/track_result.h"
#include "core/pipeline/edits.h"
#include "core/pipeline/session.h"

namespace skeltrack::ui {

// An edit computed off the GUI thread: the result after it and the patches
// that undo and redo it (core/pipeline/edits.h does the work).
struct PreparedEdit {
  TrackEdit edit;
  std::shared_ptr<const TrackResult> after;
  PointPatch before_patch;
  PointPatch after_patch;
  std::string error;  // non-empty when the edit was refused (InputError text)
};

// Runs ApplyEdit on a copy of `result`; safe to call on a worker thread.
PreparedEdit PrepareEdit(std::shared_ptr<const TrackResult> result,
                         const TrackEdit& edit);

// The review state of one track result: the result as the track run wrote it,
// the edits made since (the edit log), the current result, and the session
// file that persists them. Not a QObject: the undo commands drive it, and it
// tells its owner about a new result through a callback. Every change of the
// edit log is written to the session file at once (atomically), so a crash
// loses nothing; reopening replays the log (LoadSession + ReplayEdits).
class ReviewSession {
 public:
  using ResultCallback = std::function<void(std::shared_ptr<const TrackResult>)>;

  // `edits` are the log's edits already contained in `current` (a reopened
  // session); `session_file` may be empty (then nothing is written until
  // SetSessionFile).
  ReviewSession(Session session, std::shared_ptr<const TrackResult> current,
                std::filesystem::path session_file, ResultCallback on_result);

  const Session& session() const { return session_; }
  std::shared_ptr<const TrackResult> current() const { return current_; }
  const std::filesystem::path& session_file() const { return session_file_; }
  // Saves now and from now on to `file`.
  void SetSessionFile(const std::filesystem::path& file);
  void SetFrame(int frame);
  // Records the MODEL.json of the result's fitted skeleton (saved with the
  // session, so reopening it finds the model); saves.
  void SetModel(const std::filesystem::path& model);
  // Writes the session file (atomic); no-op without a file. Throws InputError.
  void Save() const;

  // Used by TrackEditCommand: install a result and record / drop the edit.
  void PushEdit(const TrackEdit& edit, std::shared_ptr<const TrackResult> result);
  void PopEdit(std::shared_ptr<const TrackResult> result);

 private:
  void Install(std::shared_ptr<const TrackResult> result);

  Session session_;
  std::shared_ptr<const TrackResult> current_;
  std::filesystem::path session_file_;
  ResultCallback on_result_;
};

// One review edit on the QUndoStack. The first redo installs the result
// prepared on the worker; later undo/redo restore the saved patches.
class TrackEditCommand : public QUndoCommand {
 public:
  TrackEditCommand(ReviewSession* session, PreparedEdit prepared);

  void redo() override;
  void undo() override;
  const TrackEdit& edit() const { return prepared_.edit; }

 private:
  ReviewSession* session_;
  PreparedEdit prepared_;
  bool first_redo_ = true;
};

}  // namespace skeltrack::ui
