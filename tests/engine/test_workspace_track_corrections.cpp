// Track corrections in the workspace (schema 4): landmarks dragged on a track's frames stored
// with who, when and what they replaced, per-track undo/redo across reopenings, the effective
// corrections (later edits replace earlier ones, a removal takes a point back), the same log
// as scan and curation edits (history rows), and migration of a schema-3 workspace.
#include <sqlite3.h>

#include <QTemporaryDir>
#include <QtTest>

#include "persona/core/error.h"
#include "persona/workspace/workspace.h"
#include "support/sql_exec.h"
#include "support/test_support.h"

using namespace persona;
using persona::test::expectError;
using persona::test::sqlExec;
namespace fs = std::filesystem;

namespace {
fs::path in(const QTemporaryDir& d, const char* name) {
  return fs::path(d.path().toStdString()) / name;
}

int count(const fs::path& ws, const char* table) {
  sqlite3* db = nullptr;
  sqlite3_open(ws.string().c_str(), &db);
  sqlite3_stmt* s = nullptr;
  const std::string sql = std::string("SELECT count(*) FROM ") + table;
  sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr);
  const int n = sqlite3_step(s) == SQLITE_ROW ? sqlite3_column_int(s, 0) : -1;
  sqlite3_finalize(s);
  sqlite3_close(db);
  return n;
}
}  // namespace

class TestWorkspaceTrackCorrections : public QObject {
  Q_OBJECT
 private slots:
  void editsUndoRedoAcrossReopening() {
    QTemporaryDir d;
    const fs::path ws = in(d, "t.persona-ws"), track = in(d, "actor.track.json"),
                   other = in(d, "user.track.json");
    std::int64_t second = 0;
    {
      Workspace w = Workspace::create(ws, "ana");
      QVERIFY(w.trackCorrections(track).points.empty());
      w.correctTrackPoint(track, 0, 10, 48, {101, 202}, Point2(100, 200), Point2(100, 200));
      second =
          w.correctTrackPoint(track, 0, 10, 48, {103, 204}, Point2(101, 202), Point2(100, 200));
      w.correctTrackPoint(track, 0, 20, 30, {50, 60}, std::nullopt, Point2(49, 61));
      w.correctTrackPoint(other, 1, 3, 0, {1, 2}, std::nullopt, std::nullopt);
      expectError(
          [&] {
            w.correctTrackPoint(track, 0, 10, 68, {1, 1}, {}, {});
          },
          "point", "landmark index 68 out of range");
      expectError([&] { w.correctTrackPoint(track, 0, -1, 3, {1, 1}, {}, {}); }, "frame");
      expectError(
          [&] {
            w.correctTrackPoint(track, 0, 1, 3, {std::nan(""), 1}, {}, {});
          },
          "not finite");
      QCOMPARE(w.trackCorrectionEdits(track).size(), std::size_t(3));
      // The later move of the same point replaces the earlier one.
      const TrackCorrections c = w.trackCorrections(track);
      QCOMPARE(c.points.size(), std::size_t(2));
      QCOMPARE(c.points[0].frame, 10);
      QCOMPARE(c.points[0].position, Point2(103, 204));
      QCOMPARE(c.points[0].author, std::string("ana"));
      QCOMPARE(c.falloff, TrackCorrections::kDefaultFalloff);
      QCOMPARE(fs::path(c.track), fs::absolute(track));
      QCOMPARE(w.undoTrackCorrection(track)->correction.frame, 20);
      QCOMPARE(w.correctedTracks().size(), std::size_t(2));
    }
    // Reopened by someone else: the undone edit is still undone, redo brings it back.
    Workspace w = Workspace::open(ws, "ben");
    QCOMPARE(w.checkIntegrity(), std::string("ok"));
    const auto all = w.trackCorrectionEdits(track);
    QCOMPARE(all.size(), std::size_t(3));
    QVERIFY(all[2].state == EditState::Undone);
    QCOMPARE(all[1].id, second);
    QCOMPARE(all[1].before, std::optional<Point2>(Point2(101, 202)));
    QCOMPARE(all[1].tracked, std::optional<Point2>(Point2(100, 200)));
    QVERIFY(!all[1].correction.at.empty());
    QCOMPARE(w.trackCorrections(track).points.size(), std::size_t(1));
    QCOMPARE(w.redoTrackCorrection(track)->correction.point, 30);
    QCOMPARE(w.trackCorrections(track).points.size(), std::size_t(2));
    // Undo per track: undoing the user's track leaves the actor's alone.
    QCOMPARE(w.undoTrackCorrection(other)->correction.face, 1);
    QCOMPARE(w.trackCorrections(track).points.size(), std::size_t(2));
    QVERIFY(!w.undoTrackCorrection(other));
    // A removal takes the point back to the tracker's; a new edit discards only this track's
    // redo branch.
    w.undoTrackCorrection(track);
    const std::int64_t removal =
        w.removeTrackCorrection(track, 0, 10, 48, Point2(103, 204), Point2(100, 200));
    QVERIFY(w.trackCorrectionEdits(track)[2].state == EditState::Discarded);
    QCOMPARE(w.trackCorrectionRedoStack(other).size(), std::size_t(1));
    QVERIFY(w.trackCorrections(track).points.empty());
    QVERIFY(w.trackCorrectionEdits(track).back().removal);
    QCOMPARE(w.undoTrackCorrection(track)->id, removal);
    QCOMPARE(w.trackCorrections(track).points.size(), std::size_t(1));
    QCOMPARE(w.checkIntegrity(), std::string("ok"));
    // Scan edits are untouched by all this and keep their own undo.
    QVERIFY(!w.canUndo());
    // Every action is in the shared history log: 4 do, 1 undo (first session), then redo,
    // undo, undo, discard, do, undo.
    QCOMPARE(count(ws, "track_correction_history"), 4 + 1 + 1 + 1 + 1 + 1 + 1 + 1);
  }

  // A track file tracked again after it was corrected: the corrections that no longer fit it
  // (face or frame not tracked any more, the tracker's point moved) are left out and said why;
  // the others, and the edits themselves, stay.
  void correctionsOfATrackTrackedAgainAreLeftOut() {
    QTemporaryDir d;
    const fs::path ws = in(d, "t.persona-ws"), track = in(d, "actor.track.json");
    Track t;
    FaceTrack face;
    face.id = 0;
    for (int i = 0; i < 4; ++i) {
      TrackFrame f;
      f.index = i;
      f.success = true;
      for (int k = 0; k < ibug::kCount; ++k) f.points.emplace_back(10.0 * k, i + 0.5 * k);
      face.frames.push_back(f);
    }
    t.faces.push_back(face);
    Workspace w = Workspace::create(ws, "ana");
    const auto at = [&](int frame, int point) { return t.faces[0].frames[frame].points[point]; };
    w.correctTrackPoint(track, 0, 1, 48, at(1, 48) + Point2(3, 1), std::nullopt, at(1, 48));
    w.correctTrackPoint(track, 0, 2, 30, at(2, 30) + Point2(1, 1), std::nullopt, at(2, 30));
    w.correctTrackPoint(track, 0, 3, 8, at(3, 8) + Point2(0, 2), std::nullopt, at(3, 8));
    std::vector<std::string> stale;
    QCOMPARE(w.currentTrackCorrections(track, t, &stale).points.size(), std::size_t(3));
    QVERIFY(stale.empty());

    Track again = t;  // tracked again: frame 2 lost, frame 3's chin moved by 2 px
    again.faces[0].frames[2].success = false;
    again.faces[0].frames[2].points.clear();
    again.faces[0].frames[3].points[8] += Point2(2, 0);
    const TrackCorrections c = w.currentTrackCorrections(track, again, &stale);
    QCOMPARE(c.points.size(), std::size_t(1));
    QCOMPARE(c.points[0].frame, 1);
    QCOMPARE(stale.size(), std::size_t(2));
    QVERIFY(
        QString::fromStdString(stale[0]).contains("frame 2, point 30: the face is not tracked"));
    QVERIFY(QString::fromStdString(stale[1]).contains(
        "frame 3, point 8: the tracker's point has moved"));
    QCOMPARE(correctTrack(again, c).faces[0].frames[1].points[48], at(1, 48) + Point2(3, 1));
    Track otherFace = t;
    otherFace.faces[0].id = 1;
    stale.clear();
    QVERIFY(w.currentTrackCorrections(track, otherFace, &stale).points.empty());
    QCOMPARE(stale.size(), std::size_t(3));
    QVERIFY(QString::fromStdString(stale[0]).contains("the track has no face 0"));
    QCOMPARE(w.trackCorrections(track).points.size(), std::size_t(3));  // the edits stay
  }

  void migratesVersion3Workspaces() {
    QTemporaryDir d;
    const fs::path ws = in(d, "v3.persona-ws"), track = in(d, "actor.track.json");
    {
      Workspace w = Workspace::create(ws, "ana");
      w.decide("bs000_N_N_0", true);
      w.addSource(SourceKind::Track, track);
    }
    // What a schema-3 program wrote: no track correction tables.
    sqlExec(ws,
            "DELETE FROM schema_version; INSERT INTO schema_version VALUES (3, 'x');"
            "DROP TABLE track_correction_history; DROP TABLE track_corrections;");
    {
      Workspace w = Workspace::open(ws, "ben");
      QCOMPARE(w.review("bs000_N_N_0").accepted, std::optional<bool>(true));
      QCOMPARE(w.sources(SourceKind::Track).size(), std::size_t(1));
      w.correctTrackPoint(track, 0, 1, 2, {3, 4}, std::nullopt, std::nullopt);
      QCOMPARE(w.trackCorrections(track).points.size(), std::size_t(1));
      QCOMPARE(w.checkIntegrity(), std::string("ok"));
    }
    // Migrated once: the version is 4 and reopening keeps the edit.
    QCOMPARE(count(ws, "track_corrections"), 1);
    Workspace w = Workspace::open(ws, "cy");
    QCOMPARE(w.trackCorrectionUndoStack(track).size(), std::size_t(1));
    // A workspace of a newer schema is refused.
    sqlExec(ws, "INSERT INTO schema_version VALUES (5, 'y');");
    expectError([&] { Workspace::open(ws, "dee"); }, "schema version 5");
  }
};

QTEST_GUILESS_MAIN(TestWorkspaceTrackCorrections)
#include "test_workspace_track_corrections.moc"
