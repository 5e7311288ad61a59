#include "ui/review_session.h"

#include <QString>
#include <exception>

namespace skeltrack::ui {

PreparedEdit PrepareEdit(std::shared_ptr<const TrackResult> result,
                         const TrackEdit& edit) {
  PreparedEdit prepared;
  prepared.edit = edit;
  try {
    auto after = std::make_shared<TrackResult>(*result);
    const EditFootprint footprint = FootprintOf(*after, edit);
    prepared.before_patch = CapturePatch(*after, footprint);
    ApplyEdit(edit, after.get());
    prepared.after_patch = CapturePatch(*after, footprint);
    prepared.after = std::move(after);
  } catch (const std::exception& e) {
    prepared.error = e.what();
  }
  return prepared;
}

ReviewSession::ReviewSession(Session session, std::shared_ptr<const TrackResult> current,
                             std::filesystem::path session_file, ResultCallback on_result)
    : session_(std::move(session)),
      current_(std::move(current)),
      session_file_(std::move(session_file)),
      on_result_(std::move(on_result)) {}

void ReviewSession::SetSessionFile(const std::filesystem::path& file) {
  session_file_ = file;
  Save();
}

void ReviewSession::SetFrame(int frame) { session_.frame = frame; }

void ReviewSession::SetModel(const std::filesystem::path& model) {
  if (session_.model == model) return;
  session_.model = model;
  Save();
}

void ReviewSession::Save() const {
  if (session_file_.empty()) return;
  SaveSession(session_file_, session_);
}

void ReviewSession::Install(std::shared_ptr<const TrackResult> result) {
  current_ = std::move(result);
  if (on_result_) on_result_(current_);
}

void ReviewSession::PushEdit(const TrackEdit& edit,
                             std::shared_ptr<const TrackResult> result) {
  session_.edits.push_back(edit);
  Save();
  Install(std::move(result));
}

void ReviewSession::PopEdit(std::shared_ptr<const TrackResult> result) {
  if (!session_.edits.empty()) session_.edits.pop_back();
  Save();
  Install(std::move(result));
}

TrackEditCommand::TrackEditCommand(ReviewSession* session, PreparedEdit prepared)
    : session_(session), prepared_(std::move(prepared)) {
  setText(QString::fromStdString(Describe(prepared_.edit)));
}

void TrackEditCommand::redo() {
  std::shared_ptr<const TrackResult> after;
  if (first_redo_ && prepared_.after) {
    after = std::move(prepared_.after);
    first_redo_ = false;
  } else {
    auto copy = std::make_shared<TrackResult>(*session_->current());
    RestorePatch(prepared_.after_patch, copy.get());
    after = std::move(copy);
  }
  prepared_.after.reset();
  session_->PushEdit(prepared_.edit, std::move(after));
}

void TrackEditCommand::undo() {
  auto copy = std::make_shared<TrackResult>(*session_->current());
  RestorePatch(prepared_.before_patch, copy.get());
  session_->PopEdit(std::move(copy));
}

}  // namespace skeltrack::ui
