#include "persona/workspace/workspace.h"

#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <map>
#include <system_error>
#include <tuple>

#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/scan/contour.h"

namespace persona {

std::string_view toString(SourceKind k) {
  switch (k) {
    case SourceKind::Database:
      return "database";
    case SourceKind::WorkFolder:
      return "work";
    case SourceKind::Model:
      return "model";
    case SourceKind::Track:
      return "track";
    case SourceKind::Persona:
      return "persona";
    case SourceKind::Keyframes:
      return "keyframes";
    case SourceKind::Video:
      return "video";
  }
  return "database";
}

std::string_view toString(EditKind k) {
  switch (k) {
    case EditKind::Landmark:
      return "landmark";
    case EditKind::Contour:
      return "contour";
    case EditKind::Decision:
      return "decision";
    case EditKind::Note:
      return "note";
    case EditKind::Reset:
      return "reset";
  }
  return "note";
}

std::string_view toString(EditState s) {
  switch (s) {
    case EditState::Active:
      return "active";
    case EditState::Undone:
      return "undone";
    case EditState::Discarded:
      return "discarded";
  }
  return "active";
}

namespace {

template <typename E, int N>
E parseEnum(const std::string& text, const E (&all)[N], const std::string& file,
            const char* field) {
  for (E e : all)
    if (toString(e) == text) return e;
  throw FormatError("unknown value '" + text + "'", file, -1, field);
}
constexpr SourceKind kSourceKinds[] = {
    SourceKind::Database, SourceKind::WorkFolder, SourceKind::Model, SourceKind::Track,
    SourceKind::Persona,  SourceKind::Keyframes,  SourceKind::Video};
constexpr EditKind kEditKinds[] = {EditKind::Landmark, EditKind::Contour, EditKind::Decision,
                                   EditKind::Note, EditKind::Reset};
constexpr EditState kEditStates[] = {EditState::Active, EditState::Undone, EditState::Discarded};

std::string nowUtc() {
  using namespace std::chrono;
  const auto now = system_clock::now();
  const std::time_t t = system_clock::to_time_t(now);
  const auto ms = duration_cast<milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return buf;
}

constexpr const char* kSchema = R"sql(
CREATE TABLE schema_version(version INTEGER NOT NULL, created_at TEXT NOT NULL);
CREATE TABLE sources(
  id INTEGER PRIMARY KEY,
  kind TEXT NOT NULL CHECK(kind IN ('database','work','model','track','persona','keyframes',
                                    'video')),
  path TEXT NOT NULL,
  added_at TEXT NOT NULL,
  UNIQUE(kind, path));
CREATE TABLE scans(stem TEXT PRIMARY KEY, first_edit_at TEXT NOT NULL);
CREATE TABLE edits(
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  scan TEXT NOT NULL REFERENCES scans(stem),
  kind TEXT NOT NULL CHECK(kind IN ('landmark','contour','decision','note','reset')),
  point INTEGER,
  x REAL, y REAL, z REAL,
  before_x REAL, before_y REAL, before_z REAL,
  auto_x REAL, auto_y REAL, auto_z REAL,
  accepted INTEGER CHECK(accepted IN (0, 1)),
  text TEXT NOT NULL DEFAULT '',
  author TEXT NOT NULL,
  at TEXT NOT NULL,
  state TEXT NOT NULL DEFAULT 'active' CHECK(state IN ('active','undone','discarded')));
CREATE INDEX edits_by_scan ON edits(scan, id);
CREATE INDEX edits_by_state ON edits(state, id);
CREATE TABLE history(
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  edit INTEGER NOT NULL REFERENCES edits(id),
  action TEXT NOT NULL CHECK(action IN ('do','undo','redo','discard')),
  author TEXT NOT NULL,
  at TEXT NOT NULL);
)sql";

// Schema 3: Persona curation. 'original' is the Persona file's text before its first edit;
// 'arguments' serializeCurationEdit(), 'replaced' curationReplaced() (JSON text).
constexpr const char* kCurationSchema = R"sql(
CREATE TABLE personas(
  path TEXT PRIMARY KEY,
  original TEXT NOT NULL,
  original_identity TEXT NOT NULL,
  first_edit_at TEXT NOT NULL,
  saved_identity TEXT,
  saved_at TEXT);
CREATE TABLE curation_edits(
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  persona TEXT NOT NULL REFERENCES personas(path),
  op TEXT NOT NULL CHECK(op IN ('delete-mask','move-mask','merge','split','prefer','prune')),
  arguments TEXT NOT NULL,
  description TEXT NOT NULL,
  replaced TEXT NOT NULL,
  author TEXT NOT NULL,
  at TEXT NOT NULL,
  state TEXT NOT NULL DEFAULT 'active' CHECK(state IN ('active','undone','discarded')));
CREATE INDEX curation_by_persona ON curation_edits(persona, id);
CREATE TABLE curation_history(
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  edit INTEGER NOT NULL REFERENCES curation_edits(id),
  action TEXT NOT NULL CHECK(action IN ('do','undo','redo','discard')),
  author TEXT NOT NULL,
  at TEXT NOT NULL);
)sql";

// Schema 4: track corrections, keyed by the track file's path (as its source row holds it).
// x, y: the corrected position (NULL for a removal); before_*: what was shown before the
// edit; tracked_*: the tracker's position. The point's CHECK is the iBUG scheme's range, fixed
// in the stored schema (a change of scheme would be a new schema version).
static_assert(ibug::kCount == 68, "track_corrections.point CHECK(point BETWEEN 0 AND 67)");
constexpr const char* kTrackCorrectionSchema = R"sql(
CREATE TABLE track_corrections(
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  track TEXT NOT NULL,
  op TEXT NOT NULL CHECK(op IN ('move','remove')),
  face INTEGER NOT NULL CHECK(face >= 0),
  frame INTEGER NOT NULL CHECK(frame >= 0),
  point INTEGER NOT NULL CHECK(point BETWEEN 0 AND 67),
  x REAL, y REAL,
  before_x REAL, before_y REAL,
  tracked_x REAL, tracked_y REAL,
  author TEXT NOT NULL,
  at TEXT NOT NULL,
  state TEXT NOT NULL DEFAULT 'active' CHECK(state IN ('active','undone','discarded')));
CREATE INDEX track_corrections_by_track ON track_corrections(track, id);
CREATE TABLE track_correction_history(
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  edit INTEGER NOT NULL REFERENCES track_corrections(id),
  action TEXT NOT NULL CHECK(action IN ('do','undo','redo','discard')),
  author TEXT NOT NULL,
  at TEXT NOT NULL);
)sql";

// One prepared statement; reset on destruction.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql, const std::string& file) : db_(db), file_(file) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK)
      throw IoError(std::string("SQLite: ") + sqlite3_errmsg(db), file_);
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int i, std::int64_t v) { return check(sqlite3_bind_int64(stmt_, i, v)); }
  Statement& bind(int i, int v) { return check(sqlite3_bind_int(stmt_, i, v)); }
  Statement& bind(int i, double v) { return check(sqlite3_bind_double(stmt_, i, v)); }
  Statement& bind(int i, const std::string& v) {
    return check(
        sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
  }
  Statement& bindNull(int i) { return check(sqlite3_bind_null(stmt_, i)); }
  Statement& bindPoint(int first, const std::optional<Point3>& p) {
    for (int k = 0; k < 3; ++k) {
      if (p)
        bind(first + k, (*p)[k]);
      else
        bindNull(first + k);
    }
    return *this;
  }
  // True while a row is available.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw IoError(std::string("SQLite: ") + sqlite3_errmsg(db_), file_);
  }
  void run() {
    while (step()) {
    }
  }
  bool isNull(int c) const { return sqlite3_column_type(stmt_, c) == SQLITE_NULL; }
  std::int64_t integer(int c) const { return sqlite3_column_int64(stmt_, c); }
  double real(int c) const { return sqlite3_column_double(stmt_, c); }
  std::string text(int c) const {
    const auto* t = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, c));
    return t ? std::string(t, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, c)))
             : std::string();
  }
  std::optional<Point3> point(int c) const {
    if (isNull(c)) return std::nullopt;
    return Point3(real(c), real(c + 1), real(c + 2));
  }

 private:
  Statement& check(int rc) {
    if (rc != SQLITE_OK) throw IoError(std::string("SQLite: ") + sqlite3_errmsg(db_), file_);
    return *this;
  }
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  const std::string& file_;
};

constexpr const char* kEditColumns =
    "SELECT id, scan, kind, point, x, y, z, before_x, before_y, before_z, auto_x, auto_y, "
    "auto_z, accepted, text, author, at, state FROM edits ";

}  // namespace

struct Workspace::Impl {
  std::filesystem::path path;
  std::string file;  // path as text, for errors
  std::string author;
  sqlite3* db = nullptr;

  ~Impl() {
    if (db) sqlite3_close_v2(db);
  }

  void exec(const char* sql) const {
    char* err = nullptr;
    if (sqlite3_exec(db, sql, nullptr, nullptr, &err) != SQLITE_OK) {
      std::string msg = err ? err : sqlite3_errmsg(db);
      sqlite3_free(err);
      throw IoError("SQLite: " + msg, file);
    }
  }

  // Runs f inside BEGIN IMMEDIATE ... COMMIT; rolls back on any exception.
  template <typename F>
  auto transaction(F&& f) {
    exec("BEGIN IMMEDIATE");
    try {
      if constexpr (std::is_void_v<decltype(f())>) {
        f();
        exec("COMMIT");
      } else {
        auto r = f();
        exec("COMMIT");
        return r;
      }
    } catch (...) {
      sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
      throw;
    }
  }

  Edit readEdit(const Statement& s) const {
    Edit e;
    e.id = s.integer(0);
    e.scan = s.text(1);
    e.kind = parseEnum(s.text(2), kEditKinds, file, "edits.kind");
    e.point = s.isNull(3) ? -1 : static_cast<int>(s.integer(3));
    if (auto v = s.point(4)) e.value = *v;
    e.before = s.point(7);
    e.automatic = s.point(10);
    e.accepted = !s.isNull(13) && s.integer(13) != 0;
    e.text = s.text(14);
    e.author = s.text(15);
    e.at = s.text(16);
    e.state = parseEnum(s.text(17), kEditStates, file, "edits.state");
    return e;
  }

  std::vector<Edit> query(const std::string& where, const std::string& arg = {},
                          bool bindArg = false) const {
    const std::string sql = std::string(kEditColumns) + where;
    Statement s(db, sql.c_str(), file);
    if (bindArg) s.bind(1, arg);
    std::vector<Edit> out;
    while (s.step()) out.push_back(readEdit(s));
    return out;
  }

  // The logs of edits with the same states and actions: scan edits, curation edits and
  // track corrections.
  struct EditLog {
    const char* edits;    // the table of edits (a 'state' column)
    const char* history;  // the table of their actions (edit, action, author, at)
    const char* key;      // the column naming what an edit belongs to (its undo stack)
  };
  static constexpr EditLog kScanLog{"edits", "history", "scan"};
  static constexpr EditLog kCurationLog{"curation_edits", "curation_history", "persona"};
  static constexpr EditLog kTrackLog{"track_corrections", "track_correction_history", "track"};

  void log(const EditLog& t, std::int64_t edit, const char* action, const std::string& at) const {
    const std::string sql =
        std::string("INSERT INTO ") + t.history + "(edit, action, author, at) VALUES (?, ?, ?, ?)";
    Statement(db, sql.c_str(), file)
        .bind(1, edit)
        .bind(2, std::string(action))
        .bind(3, author)
        .bind(4, at)
        .run();
  }
  void log(std::int64_t edit, const char* action, const std::string& at) const {
    log(kScanLog, edit, action, at);
  }
  // Sets an edit's state and logs the action, in the caller's transaction.
  void setState(const EditLog& t, std::int64_t edit, const char* state, const char* action) const {
    const std::string sql = std::string("UPDATE ") + t.edits + " SET state = ? WHERE id = ?";
    Statement(db, sql.c_str(), file).bind(1, std::string(state)).bind(2, edit).run();
    log(t, edit, action, nowUtc());
  }

  // A new edit ends its key's redo branch: its undone edits become discarded (logged), in the
  // caller's transaction.
  void discardRedo(const EditLog& t, const std::string& key, const std::string& at) const {
    const std::string where = std::string(" WHERE state = 'undone' AND ") + t.key + " = ?";
    const std::string pick = std::string("SELECT id FROM ") + t.edits + where + " ORDER BY id";
    Statement undone(db, pick.c_str(), file);
    undone.bind(1, key);
    std::vector<std::int64_t> ids;
    while (undone.step()) ids.push_back(undone.integer(0));
    for (auto id : ids) log(t, id, "discard", at);
    const std::string update =
        std::string("UPDATE ") + t.edits + " SET state = 'discarded'" + where;
    Statement(db, update.c_str(), file).bind(1, key).run();
  }

  std::int64_t insert(const Edit& e) {
    return transaction([&] {
      const std::string at = nowUtc();
      discardRedo(kScanLog, e.scan, at);
      Statement(db, "INSERT OR IGNORE INTO scans(stem, first_edit_at) VALUES (?, ?)", file)
          .bind(1, e.scan)
          .bind(2, at)
          .run();
      Statement s(db,
                  "INSERT INTO edits(scan, kind, point, x, y, z, before_x, before_y, before_z, "
                  "auto_x, auto_y, auto_z, accepted, text, author, at, state) VALUES "
                  "(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, 'active')",
                  file);
      s.bind(1, e.scan).bind(2, std::string(toString(e.kind)));
      if (e.point >= 0)
        s.bind(3, e.point);
      else
        s.bindNull(3);
      const bool positional = e.kind == EditKind::Landmark || e.kind == EditKind::Contour;
      s.bindPoint(4, positional ? std::optional<Point3>(e.value) : std::nullopt);
      s.bindPoint(7, e.before);
      s.bindPoint(10, e.automatic);
      if (e.kind == EditKind::Decision)
        s.bind(13, e.accepted ? 1 : 0);
      else
        s.bindNull(13);
      s.bind(14, e.text).bind(15, author).bind(16, at);
      s.run();
      const std::int64_t id = sqlite3_last_insert_rowid(db);
      log(id, "do", at);
      return id;
    });
  }

  // 'pickSql' with a ? for the scan when 'scan' is not empty.
  std::optional<Edit> move(const std::string& pickSql, const std::string& scan,
                           const char* newState, const char* action) {
    return transaction([&]() -> std::optional<Edit> {
      auto picked = query(pickSql, scan, !scan.empty());
      if (picked.empty()) return std::nullopt;
      Edit e = picked.front();
      setState(kScanLog, e.id, newState, action);
      e.state = parseEnum(newState, kEditStates, file, "edits.state");
      return e;
    });
  }
};

namespace {
// Brings a workspace of an older schema to kSchemaVersion, in one transaction (a failure
// leaves the file as it was). 1 → 2: sources may be keyframes and videos (the CHECK of
// 'kind' is part of the table, so the table is rebuilt). 2 → 3: the curation tables.
// 3 → 4: the track correction tables.
void migrate(Workspace::Impl& impl, std::int64_t from) {
  impl.transaction([&] {
    if (from < 2) {
      impl.exec(R"sql(
ALTER TABLE sources RENAME TO sources_v1;
CREATE TABLE sources(
  id INTEGER PRIMARY KEY,
  kind TEXT NOT NULL CHECK(kind IN ('database','work','model','track','persona','keyframes',
                                    'video')),
  path TEXT NOT NULL,
  added_at TEXT NOT NULL,
  UNIQUE(kind, path));
INSERT INTO sources(id, kind, path, added_at) SELECT id, kind, path, added_at FROM sources_v1;
DROP TABLE sources_v1;
)sql");
    }
    if (from < 3) impl.exec(kCurationSchema);
    if (from < 4) impl.exec(kTrackCorrectionSchema);
    Statement(impl.db, "INSERT INTO schema_version(version, created_at) VALUES (?, ?)", impl.file)
        .bind(1, Workspace::kSchemaVersion)
        .bind(2, nowUtc())
        .run();
  });
}

std::unique_ptr<Workspace::Impl> connect(const std::filesystem::path& file, std::string author,
                                         bool create) {
  auto impl = std::make_unique<Workspace::Impl>();
  impl->path = std::filesystem::absolute(file);
  impl->file = impl->path.string();
  impl->author = author.empty() ? std::string("unknown") : std::move(author);
  std::error_code ec;
  const bool exists = std::filesystem::exists(impl->path, ec);
  if (create && exists) throw IoError("a file of that name already exists", impl->file);
  if (!create && !exists) throw IoError("no such workspace", impl->file);
  const int flags = create ? (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE) : SQLITE_OPEN_READWRITE;
  if (sqlite3_open_v2(impl->file.c_str(), &impl->db, flags, nullptr) != SQLITE_OK) {
    const std::string msg = impl->db ? sqlite3_errmsg(impl->db) : "out of memory";
    throw IoError("cannot open workspace: " + msg, impl->file);
  }
  sqlite3_busy_timeout(impl->db, 5000);
  sqlite3_extended_result_codes(impl->db, 1);
  try {
    // Reading the header detects files that are not SQLite databases at all.
    Statement(impl->db, "PRAGMA schema_version", impl->file).run();
  } catch (const IoError&) {
    throw FormatError("not a workspace (not an SQLite database)", impl->file);
  }
  impl->exec("PRAGMA journal_mode = WAL");
  impl->exec("PRAGMA synchronous = FULL");
  impl->exec("PRAGMA foreign_keys = ON");
  if (create) {
    impl->transaction([&] {
      impl->exec(kSchema);
      impl->exec(kCurationSchema);
      impl->exec(kTrackCorrectionSchema);
      Statement(impl->db, "INSERT INTO schema_version(version, created_at) VALUES (?, ?)",
                impl->file)
          .bind(1, Workspace::kSchemaVersion)
          .bind(2, nowUtc())
          .run();
    });
  } else {
    // The statements are finished before a migration rebuilds tables (an open one locks them).
    const std::int64_t version = [&] {
      Statement t(impl->db,
                  "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = "
                  "'schema_version'",
                  impl->file);
      t.step();
      if (t.integer(0) == 0)
        throw FormatError("not a workspace (no schema_version table)", impl->file);
      Statement v(impl->db, "SELECT max(version) FROM schema_version", impl->file);
      if (!v.step() || v.isNull(0))
        throw FormatError("empty schema_version", impl->file, -1, "schema_version");
      return v.integer(0);
    }();
    if (version < Workspace::kSchemaVersion) migrate(*impl, version);
    if (version > Workspace::kSchemaVersion)
      throw VersionError("workspace schema version " + std::to_string(version) +
                             " is newer than this program's (" +
                             std::to_string(Workspace::kSchemaVersion) + ")",
                         impl->file, -1, "schema_version");
  }
  return impl;
}
}  // namespace

Workspace::Workspace(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Workspace::Workspace(Workspace&&) noexcept = default;
Workspace& Workspace::operator=(Workspace&&) noexcept = default;
Workspace::~Workspace() = default;

Workspace Workspace::create(const std::filesystem::path& file, std::string author) {
  return Workspace(connect(file, std::move(author), true));
}
Workspace Workspace::open(const std::filesystem::path& file, std::string author) {
  return Workspace(connect(file, std::move(author), false));
}

const std::filesystem::path& Workspace::file() const { return impl_->path; }
const std::string& Workspace::author() const { return impl_->author; }

void Workspace::addSource(SourceKind kind, const std::filesystem::path& path) {
  const std::string p = std::filesystem::absolute(path).lexically_normal().string();
  impl_->transaction([&] {
    Statement(impl_->db, "INSERT OR IGNORE INTO sources(kind, path, added_at) VALUES (?, ?, ?)",
              impl_->file)
        .bind(1, std::string(toString(kind)))
        .bind(2, p)
        .bind(3, nowUtc())
        .run();
  });
}

void Workspace::removeSource(SourceKind kind, const std::filesystem::path& path) {
  const std::string p = std::filesystem::absolute(path).lexically_normal().string();
  impl_->transaction([&] {
    Statement(impl_->db, "DELETE FROM sources WHERE kind = ? AND path = ?", impl_->file)
        .bind(1, std::string(toString(kind)))
        .bind(2, p)
        .run();
  });
}

std::vector<WorkspaceSource> Workspace::sources() const {
  Statement s(impl_->db, "SELECT kind, path, added_at FROM sources ORDER BY id", impl_->file);
  std::vector<WorkspaceSource> out;
  while (s.step())
    out.push_back(
        {parseEnum(s.text(0), kSourceKinds, impl_->file, "sources.kind"), s.text(1), s.text(2)});
  return out;
}

std::vector<std::filesystem::path> Workspace::sources(SourceKind kind) const {
  std::vector<std::filesystem::path> out;
  for (const auto& s : sources())
    if (s.kind == kind) out.push_back(s.path);
  return out;
}

std::filesystem::path Workspace::database() const {
  auto v = sources(SourceKind::Database);
  return v.empty() ? std::filesystem::path() : v.front();
}
std::filesystem::path Workspace::workFolder() const {
  auto v = sources(SourceKind::WorkFolder);
  return v.empty() ? std::filesystem::path() : v.front();
}

namespace {
void checkPointEdit(const std::string& scan, int index, int count, const char* what) {
  if (scan.empty()) throw InvalidArgument("empty scan name", {}, -1, "scan");
  if (index < 0 || index >= count)
    throw InvalidArgument(std::string(what) + " index " + std::to_string(index) + " out of range",
                          scan, -1, what);
}
}  // namespace

std::int64_t Workspace::moveLandmark(const std::string& scan, int index, const Point3& value,
                                     const std::optional<Point3>& before,
                                     const std::optional<Point3>& automatic) {
  checkPointEdit(scan, index, ibug::kCount, "landmark");
  Edit e;
  e.scan = scan;
  e.kind = EditKind::Landmark;
  e.point = index;
  e.value = value;
  e.before = before;
  e.automatic = automatic;
  return impl_->insert(e);
}

std::int64_t Workspace::moveContourPoint(const std::string& scan, int index, const Point3& value,
                                         const std::optional<Point3>& before,
                                         const std::optional<Point3>& automatic) {
  checkPointEdit(scan, index, kContourPoints, "contour");
  Edit e;
  e.scan = scan;
  e.kind = EditKind::Contour;
  e.point = index;
  e.value = value;
  e.before = before;
  e.automatic = automatic;
  return impl_->insert(e);
}

std::int64_t Workspace::decide(const std::string& scan, bool accepted, const std::string& reason) {
  if (scan.empty()) throw InvalidArgument("empty scan name", {}, -1, "scan");
  if (!accepted && reason.empty())
    throw InvalidArgument("a rejection needs a reason", scan, -1, "reason");
  Edit e;
  e.scan = scan;
  e.kind = EditKind::Decision;
  e.accepted = accepted;
  e.text = reason;
  return impl_->insert(e);
}

std::int64_t Workspace::addNote(const std::string& scan, const std::string& note) {
  if (scan.empty()) throw InvalidArgument("empty scan name", {}, -1, "scan");
  Edit e;
  e.scan = scan;
  e.kind = EditKind::Note;
  e.text = note;
  return impl_->insert(e);
}

std::int64_t Workspace::resetToAutomatic(const std::string& scan) {
  if (scan.empty()) throw InvalidArgument("empty scan name", {}, -1, "scan");
  Edit e;
  e.scan = scan;
  e.kind = EditKind::Reset;
  return impl_->insert(e);
}

namespace {
// "WHERE state = '<state>'", and of one scan when 'scan' is not empty (bound as ?).
std::string whereState(const char* state, const std::string& scan) {
  return std::string("WHERE state = '") + state + "'" + (scan.empty() ? "" : " AND scan = ?");
}
}  // namespace

bool Workspace::canUndo(const std::string& scan) const { return !undoStack(scan).empty(); }
bool Workspace::canRedo(const std::string& scan) const { return !redoStack(scan).empty(); }

std::optional<Edit> Workspace::undo(const std::string& scan) {
  return impl_->move(whereState("active", scan) + " ORDER BY id DESC LIMIT 1", scan, "undone",
                     "undo");
}
std::optional<Edit> Workspace::redo(const std::string& scan) {
  return impl_->move(whereState("undone", scan) + " ORDER BY id ASC LIMIT 1", scan, "active",
                     "redo");
}

std::vector<Edit> Workspace::edits(const std::string& scan) const {
  if (scan.empty()) return impl_->query("ORDER BY id");
  return impl_->query("WHERE scan = ? ORDER BY id", scan, true);
}

std::optional<Edit> Workspace::edit(std::int64_t id) const {
  auto v = impl_->query("WHERE id = ?", std::to_string(id), true);
  if (v.empty()) return std::nullopt;
  return v.front();
}

std::vector<Edit> Workspace::undoStack(const std::string& scan) const {
  return impl_->query(whereState("active", scan) + " ORDER BY id", scan, !scan.empty());
}
std::vector<Edit> Workspace::redoStack(const std::string& scan) const {
  return impl_->query(whereState("undone", scan) + " ORDER BY id", scan, !scan.empty());
}

namespace {
void apply(ScanReview& r, const Edit& e) {
  switch (e.kind) {
    case EditKind::Landmark:
      r.landmarks[e.point] = e.value;
      break;
    case EditKind::Contour:
      r.contour[e.point] = e.value;
      break;
    case EditKind::Decision:
      r.accepted = e.accepted;
      r.reason = e.accepted ? std::string() : e.text;
      break;
    case EditKind::Note:
      r.notes.push_back(e.text);
      break;
    case EditKind::Reset:
      r.landmarks.clear();
      r.contour.clear();
      break;
  }
}
}  // namespace

ScanReview Workspace::review(const std::string& scan) const {
  ScanReview r;
  for (const auto& e : impl_->query("WHERE scan = ? AND state = 'active' ORDER BY id", scan, true))
    apply(r, e);
  return r;
}

std::map<std::string, ScanReview> Workspace::reviews() const {
  std::map<std::string, ScanReview> out;
  for (const auto& e : impl_->query("WHERE state = 'active' ORDER BY id")) apply(out[e.scan], e);
  return out;
}

Corrections Workspace::corrections() const {
  Corrections out;
  for (const auto& [stem, r] : reviews()) {
    if (!r.corrected() && !r.accepted) continue;
    ScanCorrection c;
    for (const auto& [i, p] : r.landmarks) c.landmarks[i] = p.head<2>();
    for (const auto& [i, p] : r.contour) c.contour[i] = p.head<2>();
    c.accepted = r.accepted;
    c.reason = r.reason;
    out.emplace(stem, std::move(c));
  }
  return out;
}

namespace {
// A file as the workspace keys it (Persona files, tracks): absolute, normalised, as sources.
std::string fileKey(const std::filesystem::path& file) {
  return std::filesystem::absolute(file).lexically_normal().string();
}

constexpr const char* kCurationColumns =
    "SELECT id, persona, arguments, description, replaced, author, at, state FROM "
    "curation_edits ";

std::vector<CurationRecord> queryCuration(const Workspace::Impl& impl, const std::string& where,
                                          const std::string& persona) {
  const std::string sql = std::string(kCurationColumns) + where;
  Statement s(impl.db, sql.c_str(), impl.file);
  s.bind(1, persona);
  std::vector<CurationRecord> out;
  while (s.step()) {
    CurationRecord r;
    r.id = s.integer(0);
    r.persona = s.text(1);
    r.edit = parseCurationEdit(
        s.text(2), impl.file + ": curation_edits.arguments of edit " + std::to_string(r.id));
    r.description = s.text(3);
    r.replaced = s.text(4);
    r.author = s.text(5);
    r.at = s.text(6);
    r.state = parseEnum(s.text(7), kEditStates, impl.file, "curation_edits.state");
    out.push_back(std::move(r));
  }
  return out;
}

// The stored original text, or nullopt when the Persona has no edit yet.
std::optional<std::string> storedOriginal(const Workspace::Impl& impl, const std::string& key) {
  Statement s(impl.db, "SELECT original FROM personas WHERE path = ?", impl.file);
  s.bind(1, key);
  if (!s.step()) return std::nullopt;
  return s.text(0);
}

Persona replay(const Workspace::Impl& impl, const std::string& key) {
  const auto original = storedOriginal(impl, key);
  Persona p = original ? parsePersona(*original, key + " (original stored in " + impl.file + ")")
                       : readPersona(key);
  std::vector<CurationEdit> edits;
  for (auto& r : queryCuration(impl, "WHERE persona = ? AND state = 'active' ORDER BY id", key))
    edits.push_back(std::move(r.edit));
  return curatedPersona(std::move(p), edits);
}

// Picks one edit of `key` (query(impl, pick, key).front()), sets its state and logs the action,
// in one transaction: undo and redo of curation edits and track corrections.
template <typename Record, typename Query>
std::optional<Record> moveRecord(Workspace::Impl& impl, const Workspace::Impl::EditLog& log,
                                 Query query, const std::string& key, const char* pick,
                                 const char* newState, const char* action) {
  return impl.transaction([&]() -> std::optional<Record> {
    auto picked = query(impl, pick, key);
    if (picked.empty()) return std::nullopt;
    Record r = picked.front();
    impl.setState(log, r.id, newState, action);
    const std::string field = std::string(log.edits) + ".state";
    r.state = parseEnum(newState, kEditStates, impl.file, field.c_str());
    return r;
  });
}

std::optional<CurationRecord> moveCuration(Workspace::Impl& impl, const std::string& key,
                                           const char* pick, const char* newState,
                                           const char* action) {
  return moveRecord<CurationRecord>(impl, Workspace::Impl::kCurationLog, queryCuration, key, pick,
                                    newState, action);
}
}  // namespace

std::int64_t Workspace::addCuration(const std::filesystem::path& persona,
                                    const CurationEdit& edit) {
  const std::string key = fileKey(persona);
  const auto original = storedOriginal(*impl_, key);
  const std::string originalText = original ? *original : readTextFile(key);
  Persona current = replay(*impl_, key);
  const std::string replaced = curationReplaced(current, edit);  // validates
  const std::string description = applyCuration(current, edit).description;
  return impl_->transaction([&] {
    const std::string at = nowUtc();
    if (!original) {
      const Persona parsed = parsePersona(originalText, key);
      Statement(impl_->db,
                "INSERT INTO personas(path, original, original_identity, first_edit_at) VALUES "
                "(?, ?, ?, ?)",
                impl_->file)
          .bind(1, key)
          .bind(2, originalText)
          .bind(3, personaIdentity(parsed))
          .bind(4, at)
          .run();
    }
    impl_->discardRedo(Impl::kCurationLog, key, at);
    Statement(impl_->db,
              "INSERT INTO curation_edits(persona, op, arguments, description, replaced, author, "
              "at, state) VALUES (?, ?, ?, ?, ?, ?, ?, 'active')",
              impl_->file)
        .bind(1, key)
        .bind(2, std::string(toString(edit.op)))
        .bind(3, serializeCurationEdit(edit))
        .bind(4, description)
        .bind(5, replaced)
        .bind(6, impl_->author)
        .bind(7, at)
        .run();
    const std::int64_t id = sqlite3_last_insert_rowid(impl_->db);
    impl_->log(Impl::kCurationLog, id, "do", at);
    return id;
  });
}

std::vector<CurationRecord> Workspace::curationEdits(const std::filesystem::path& persona) const {
  return queryCuration(*impl_, "WHERE persona = ? ORDER BY id", fileKey(persona));
}
std::vector<CurationRecord> Workspace::curationUndoStack(
    const std::filesystem::path& persona) const {
  return queryCuration(*impl_, "WHERE persona = ? AND state = 'active' ORDER BY id",
                       fileKey(persona));
}
std::vector<CurationRecord> Workspace::curationRedoStack(
    const std::filesystem::path& persona) const {
  return queryCuration(*impl_, "WHERE persona = ? AND state = 'undone' ORDER BY id",
                       fileKey(persona));
}
std::optional<CurationRecord> Workspace::undoCuration(const std::filesystem::path& persona) {
  return moveCuration(*impl_, fileKey(persona),
                      "WHERE persona = ? AND state = 'active' ORDER BY id DESC LIMIT 1", "undone",
                      "undo");
}
std::optional<CurationRecord> Workspace::redoCuration(const std::filesystem::path& persona) {
  return moveCuration(*impl_, fileKey(persona),
                      "WHERE persona = ? AND state = 'undone' ORDER BY id ASC LIMIT 1", "active",
                      "redo");
}

std::vector<std::filesystem::path> Workspace::curatedPersonaFiles() const {
  Statement s(impl_->db, "SELECT path FROM personas ORDER BY first_edit_at, path", impl_->file);
  std::vector<std::filesystem::path> out;
  while (s.step()) out.emplace_back(s.text(0));
  return out;
}

Persona Workspace::originalPersona(const std::filesystem::path& persona) const {
  const std::string key = fileKey(persona);
  const auto original = storedOriginal(*impl_, key);
  return original ? parsePersona(*original, key + " (original stored in " + impl_->file + ")")
                  : readPersona(key);
}

Persona Workspace::curatedPersona(const std::filesystem::path& persona) const {
  return replay(*impl_, fileKey(persona));
}

std::string Workspace::savePersona(const std::filesystem::path& persona) {
  const std::string key = fileKey(persona);
  const Persona p = replay(*impl_, key);
  const std::string text = serializePersona(p);
  writeFileAtomic(key, text);
  const std::string identity = personaIdentity(p);
  impl_->transaction([&] {
    Statement(impl_->db, "UPDATE personas SET saved_identity = ?, saved_at = ? WHERE path = ?",
              impl_->file)
        .bind(1, identity)
        .bind(2, nowUtc())
        .bind(3, key)
        .run();
  });
  return identity;
}

std::string Workspace::savedPersonaIdentity(const std::filesystem::path& persona) const {
  Statement s(impl_->db, "SELECT saved_identity FROM personas WHERE path = ?", impl_->file);
  s.bind(1, fileKey(persona));
  return s.step() ? s.text(0) : std::string();
}

namespace {
constexpr const char* kTrackColumns =
    "SELECT id, track, op, face, frame, point, x, y, before_x, before_y, tracked_x, tracked_y, "
    "author, at, state FROM track_corrections ";

std::optional<Point2> point2(const Statement& s, int c) {
  if (s.isNull(c)) return std::nullopt;
  return Point2(s.real(c), s.real(c + 1));
}

std::vector<TrackCorrectionRecord> queryTrack(const Workspace::Impl& impl, const std::string& where,
                                              const std::string& track) {
  const std::string sql = std::string(kTrackColumns) + where;
  Statement s(impl.db, sql.c_str(), impl.file);
  s.bind(1, track);
  std::vector<TrackCorrectionRecord> out;
  while (s.step()) {
    TrackCorrectionRecord r;
    r.id = s.integer(0);
    r.track = s.text(1);
    r.removal = s.text(2) == "remove";
    r.correction.face = static_cast<int>(s.integer(3));
    r.correction.frame = static_cast<int>(s.integer(4));
    r.correction.point = static_cast<int>(s.integer(5));
    if (auto p = point2(s, 6)) r.correction.position = *p;
    r.before = point2(s, 8);
    r.tracked = point2(s, 10);
    r.correction.author = s.text(12);
    r.correction.at = s.text(13);
    r.state = parseEnum(s.text(14), kEditStates, impl.file, "track_corrections.state");
    out.push_back(std::move(r));
  }
  return out;
}

std::int64_t insertTrackEdit(Workspace::Impl& impl, const std::filesystem::path& track,
                             bool removal, int face, int frame, int point,
                             const std::optional<Point2>& position,
                             const std::optional<Point2>& before,
                             const std::optional<Point2>& tracked) {
  const std::string key = fileKey(track);
  if (face < 0) throw InvalidArgument("face must not be negative", key, -1, "face");
  if (frame < 0) throw InvalidArgument("frame must not be negative", key, -1, "frame");
  if (point < 0 || point >= ibug::kCount)
    throw InvalidArgument("landmark index " + std::to_string(point) + " out of range", key, -1,
                          "point");
  for (const auto* p : {&position, &before, &tracked})
    if (*p && !(*p)->allFinite())
      throw InvalidArgument("position is not finite", key, -1, "position");
  return impl.transaction([&] {
    const std::string at = nowUtc();
    impl.discardRedo(Workspace::Impl::kTrackLog, key, at);
    Statement s(impl.db,
                "INSERT INTO track_corrections(track, op, face, frame, point, x, y, before_x, "
                "before_y, tracked_x, tracked_y, author, at, state) VALUES "
                "(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, 'active')",
                impl.file);
    s.bind(1, key).bind(2, std::string(removal ? "remove" : "move"));
    s.bind(3, face).bind(4, frame).bind(5, point);
    int column = 6;
    for (const auto* p : {&position, &before, &tracked}) {
      for (int k = 0; k < 2; ++k, ++column) {
        if (*p)
          s.bind(column, (**p)[k]);
        else
          s.bindNull(column);
      }
    }
    s.bind(12, impl.author).bind(13, at);
    s.run();
    const std::int64_t id = sqlite3_last_insert_rowid(impl.db);
    impl.log(Workspace::Impl::kTrackLog, id, "do", at);
    return id;
  });
}

std::optional<TrackCorrectionRecord> moveTrackEdit(Workspace::Impl& impl, const std::string& key,
                                                   const char* pick, const char* newState,
                                                   const char* action) {
  return moveRecord<TrackCorrectionRecord>(impl, Workspace::Impl::kTrackLog, queryTrack, key, pick,
                                           newState, action);
}
}  // namespace

std::int64_t Workspace::correctTrackPoint(const std::filesystem::path& track, int face, int frame,
                                          int point, const Point2& position,
                                          const std::optional<Point2>& before,
                                          const std::optional<Point2>& tracked) {
  return insertTrackEdit(*impl_, track, false, face, frame, point, position, before, tracked);
}

std::int64_t Workspace::removeTrackCorrection(const std::filesystem::path& track, int face,
                                              int frame, int point,
                                              const std::optional<Point2>& before,
                                              const std::optional<Point2>& tracked) {
  return insertTrackEdit(*impl_, track, true, face, frame, point, std::nullopt, before, tracked);
}

std::vector<TrackCorrectionRecord> Workspace::trackCorrectionEdits(
    const std::filesystem::path& track) const {
  return queryTrack(*impl_, "WHERE track = ? ORDER BY id", fileKey(track));
}
std::vector<TrackCorrectionRecord> Workspace::trackCorrectionUndoStack(
    const std::filesystem::path& track) const {
  return queryTrack(*impl_, "WHERE track = ? AND state = 'active' ORDER BY id", fileKey(track));
}
std::vector<TrackCorrectionRecord> Workspace::trackCorrectionRedoStack(
    const std::filesystem::path& track) const {
  return queryTrack(*impl_, "WHERE track = ? AND state = 'undone' ORDER BY id", fileKey(track));
}
std::optional<TrackCorrectionRecord> Workspace::undoTrackCorrection(
    const std::filesystem::path& track) {
  return moveTrackEdit(*impl_, fileKey(track),
                       "WHERE track = ? AND state = 'active' ORDER BY id DESC LIMIT 1", "undone",
                       "undo");
}
std::optional<TrackCorrectionRecord> Workspace::redoTrackCorrection(
    const std::filesystem::path& track) {
  return moveTrackEdit(*impl_, fileKey(track),
                       "WHERE track = ? AND state = 'undone' ORDER BY id ASC LIMIT 1", "active",
                       "redo");
}

namespace {
// The active edits replayed: per (face, frame, point) the last edit, none after a removal.
std::map<std::tuple<int, int, int>, TrackCorrectionRecord> effectiveEdits(
    std::vector<TrackCorrectionRecord> undoStack) {
  std::map<std::tuple<int, int, int>, TrackCorrectionRecord> effective;
  for (auto& r : undoStack) {
    const auto k = std::make_tuple(r.correction.face, r.correction.frame, r.correction.point);
    if (r.removal)
      effective.erase(k);
    else
      effective[k] = std::move(r);
  }
  return effective;
}

// Why a stored correction does not fit the track as it is now; empty when it does.
std::string staleness(const TrackCorrectionRecord& r, const Track& current) {
  const TrackCorrection& c = r.correction;
  const FaceTrack* face = current.findFace(c.face);
  if (!face) return "the track has no face " + std::to_string(c.face);
  const TrackFrame* frame = face->find(c.frame);
  if (!frame || !frame->success || frame->points.size() <= static_cast<std::size_t>(c.point))
    return "the face is not tracked on this frame any more";
  if (r.tracked && (frame->points[static_cast<std::size_t>(c.point)] - *r.tracked).norm() > 1e-3)
    return "the tracker's point has moved since the correction (tracked again)";
  return {};
}
}  // namespace

TrackCorrections Workspace::trackCorrections(const std::filesystem::path& track) const {
  return effectiveCorrections(track, nullptr, nullptr);
}

TrackCorrections Workspace::currentTrackCorrections(const std::filesystem::path& track,
                                                    const Track& current,
                                                    std::vector<std::string>* stale) const {
  return effectiveCorrections(track, &current, stale);
}

TrackCorrections Workspace::effectiveCorrections(const std::filesystem::path& track,
                                                 const Track* current,
                                                 std::vector<std::string>* stale) const {
  const std::string key = fileKey(track);
  TrackCorrections out;
  out.track = key;
  out.file = impl_->file + " (track corrections of " + key + ")";
  for (auto& [k, r] : effectiveEdits(trackCorrectionUndoStack(key))) {
    const std::string why = current ? staleness(r, *current) : std::string();
    if (!why.empty()) {
      if (stale)
        stale->push_back("face " + std::to_string(r.correction.face) + ", frame " +
                         std::to_string(r.correction.frame) + ", point " +
                         std::to_string(r.correction.point) + ": " + why);
      continue;
    }
    out.points.push_back(std::move(r.correction));
  }
  return out;
}

std::vector<std::filesystem::path> Workspace::correctedTracks() const {
  Statement s(impl_->db, "SELECT DISTINCT track FROM track_corrections ORDER BY track",
              impl_->file);
  std::vector<std::filesystem::path> out;
  while (s.step()) out.emplace_back(s.text(0));
  return out;
}

std::string Workspace::checkIntegrity() const {
  {
    Statement s(impl_->db, "PRAGMA integrity_check", impl_->file);
    if (s.step()) {
      const std::string r = s.text(0);
      if (r != "ok") return r;
    }
  }
  Statement fk(impl_->db, "PRAGMA foreign_key_check", impl_->file);
  if (fk.step()) return "foreign key violation in table " + fk.text(0);
  // The undo invariant: within a scan, every undone edit is newer than every active one.
  Statement inv(impl_->db,
                "SELECT u.scan FROM edits u JOIN edits a ON a.scan = u.scan "
                "WHERE u.state = 'undone' AND a.state = 'active' AND u.id < a.id LIMIT 1",
                impl_->file);
  if (inv.step()) return "an undone edit of " + inv.text(0) + " is older than an active one";
  Statement cur(impl_->db,
                "SELECT u.persona FROM curation_edits u JOIN curation_edits a ON a.persona = "
                "u.persona WHERE u.state = 'undone' AND a.state = 'active' AND u.id < a.id "
                "LIMIT 1",
                impl_->file);
  if (cur.step())
    return "an undone curation edit of " + cur.text(0) + " is older than an active one";
  Statement tr(impl_->db,
               "SELECT u.track FROM track_corrections u JOIN track_corrections a ON a.track = "
               "u.track WHERE u.state = 'undone' AND a.state = 'active' AND u.id < a.id LIMIT 1",
               impl_->file);
  if (tr.step())
    return "an undone track correction of " + tr.text(0) + " is older than an active one";
  return "ok";
}

}  // namespace persona
