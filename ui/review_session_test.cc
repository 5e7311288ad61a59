// QtTest: review edits as undo commands, the persistent edit log, replay on
// reopening, and atomic session saves.
#include <QUndoStack>
#include <QtTest/QtTest>
#include <filesystem>

#include "core/pipeline/session.h"
#include "core/util/atomic_file.h"
#include "ui/review_session.h"

namespace skeltrack::ui {
namespace {

namespace fs = std::filesystem;

std::shared_ptr<const TrackResult> MakeResult() {
  auto result = std::make_shared<TrackResult>();
  result->labels = {"LKNE", "RKNE", "LANK", "RANK"};
  result->camera_names = {"cam_0", "cam_1"};
  result->Resize(100);
  for (int f = 0; f < 100; ++f) {
    for (int l = 0; l < 4; ++l) {
      LabelledPoint& p = result->At(f, l);
      p.position_mm = Eigen::Vector3d(100.0 * l, 3.0 * f, 400.0 + 10.0 * l);
      p.source = (f >= 40 && f < 50 && l == 3) ? MarkerSource::kMissing
                                               : MarkerSource::kTrinocular;
      p.flagged = (f == 60 && l == 1);
    }
  }
  return result;
}

bool SamePoints(const TrackResult& a, const TrackResult& b) {
  if (a.points.size() != b.points.size()) return false;
  for (size_t i = 0; i < a.points.size(); ++i) {
    if (a.points[i].source != b.points[i].source ||
        (a.points[i].position_mm - b.points[i].position_mm).norm() > 1e-9 ||
        a.points[i].flagged != b.points[i].flagged) {
      return false;
    }
  }
  return true;
}

fs::path TempDir(const char* name) {
  const fs::path dir = fs::path(SKELTRACK_TEST_TMP_DIR) / "review_session_test" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

}  // namespace

class ReviewSessionTest : public QObject {
  Q_OBJECT

 private slots:
  void UndoRedoRestoresEveryState() {
    const auto base = MakeResult();
    const fs::path dir = TempDir("undo");
    int installs = 0;
    ReviewSession review(Session{.capture_dir = dir / "capture"}, base, dir / "s.json",
                         [&](std::shared_ptr<const TrackResult>) { ++installs; });
    QUndoStack stack;
    const std::vector<TrackEdit> edits = {{EditKind::kSwap, "LKNE", "RKNE", 30, -1},
                                          {EditKind::kFillGap, "RANK", "", 40, 49},
                                          {EditKind::kConfirm, "RKNE", "", 0, -1}};
    std::vector<std::shared_ptr<const TrackResult>> states = {review.current()};
    for (const TrackEdit& edit : edits) {
      PreparedEdit prepared = PrepareEdit(review.current(), edit);
      QVERIFY2(prepared.error.empty(), prepared.error.c_str());
      stack.push(new TrackEditCommand(&review, std::move(prepared)));
      states.push_back(review.current());
    }
    QCOMPARE(installs, 3);
    QCOMPARE(review.session().edits.size(), size_t{3});
    // The swap moved RKNE's flag (frame 60) to LKNE; confirm cleared RKNE.
    QVERIFY(review.current()->At(60, 0).flagged == false);
    QCOMPARE(review.current()->At(45, 3).source, MarkerSource::kEdited);
    QCOMPARE(review.current()->At(31, 0).position_mm.x(), 100.0);

    for (int i = 2; i >= 0; --i) {
      stack.undo();
      QVERIFY(SamePoints(*review.current(), *states[i]));
      QCOMPARE(review.session().edits.size(), size_t(i));
      QCOMPARE(LoadSession(dir / "s.json").edits.size(), size_t(i));
    }
    QVERIFY(SamePoints(*review.current(), *base));
    for (int i = 1; i <= 3; ++i) {
      stack.redo();
      QVERIFY(SamePoints(*review.current(), *states[i]));
    }
    QCOMPARE(LoadSession(dir / "s.json").edits, edits);
  }

  void EditLogReplaysToTheSameResult() {
    const auto base = MakeResult();
    const fs::path dir = TempDir("replay");
    ReviewSession review(
        Session{.capture_dir = dir / "capture", .result_dir = dir / "out"}, base,
        dir / "review" / "session.json", nullptr);
    QUndoStack stack;
    for (const TrackEdit& edit : {TrackEdit{EditKind::kRelabel, "LANK", "RANK", 45, 47},
                                  TrackEdit{EditKind::kUnlabel, "LKNE", "", 10, 10},
                                  TrackEdit{EditKind::kSwap, "RKNE", "LANK", 80, -1}}) {
      stack.push(new TrackEditCommand(&review, PrepareEdit(review.current(), edit)));
    }
    stack.undo();  // the swap is not in the log any more
    // Reopen as the studio does after a crash: load the log, replay it.
    const Session reopened = LoadSession(dir / "review");
    QCOMPARE(reopened.edits.size(), size_t{2});
    QCOMPARE(reopened.result_dir, (dir / "out").lexically_normal());
    const TrackResult replayed = ReplayEdits(*base, reopened.edits);
    QVERIFY(SamePoints(replayed, *review.current()));
    QCOMPARE(replayed.At(46, 3).source, MarkerSource::kEdited);
    QCOMPARE(replayed.At(10, 0).source, MarkerSource::kMissing);
  }

  void RefusedEditReportsAndChangesNothing() {
    const auto base = MakeResult();
    const PreparedEdit prepared =
        PrepareEdit(base, {EditKind::kSwap, "LKNE", "NOPE", 0, -1});
    QVERIFY(!prepared.error.empty());
    QVERIFY(QString::fromStdString(prepared.error).contains(QStringLiteral("NOPE")));
    QVERIFY(!prepared.after);
  }

  void SessionSaveIsAtomic() {
    // A session written over an existing one is never seen half-written: the
    // file is either the old or the new version, and no temporary remains.
    const fs::path dir = TempDir("atomic");
    const auto base = MakeResult();
    ReviewSession review(Session{.capture_dir = dir / "capture"}, base, dir / "s.json",
                         nullptr);
    QUndoStack stack;
    for (int i = 0; i < 30; ++i) {
      stack.push(new TrackEditCommand(
          &review,
          PrepareEdit(review.current(), {EditKind::kConfirm, "RKNE", "", i, i})));
      const std::string text = ReadFileToString(dir / "s.json");
      QVERIFY(text.size() > 20 && text.back() == '\n');
      QCOMPARE(LoadSession(dir / "s.json").edits.size(), size_t(i + 1));
    }
    int files = 0;
    for (const auto& entry : fs::directory_iterator(dir)) {
      ++files;
      QCOMPARE(QString::fromStdString(entry.path().filename().string()),
               QStringLiteral("s.json"));
    }
    QCOMPARE(files, 1);
  }
};

}  // namespace skeltrack::ui

QTEST_GUILESS_MAIN(skeltrack::ui::ReviewSessionTest)
#include "review_session_test.moc"
