#pragma once
// Runs SQL on a workspace file behind the Workspace class's back (as another program would),
// through the SQLite library itself: for tests of migration and of refusing foreign files.
#include <sqlite3.h>

#include <QtTest>
#include <filesystem>

namespace persona::test {

inline void sqlExec(const std::filesystem::path& file, const char* sql) {
  sqlite3* db = nullptr;
  QCOMPARE(sqlite3_open(file.string().c_str(), &db), SQLITE_OK);
  char* error = nullptr;
  const int rc = sqlite3_exec(db, sql, nullptr, nullptr, &error);
  const QString message = error ? QString::fromUtf8(error) : QString();
  sqlite3_free(error);
  sqlite3_close(db);
  QVERIFY2(rc == SQLITE_OK, qPrintable(message));
}

}  // namespace persona::test
