// Studio workspaces (Workspace::open on a file somebody hands over, then everything the
// studio and `persona prep --workspace` read from it). The workspace is an SQLite file and
// SQLite opens only paths, so each input is written to a temporary file first.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <system_error>

#include "fuzz_support.h"
#include "persona/workspace/workspace.h"

namespace {
const std::filesystem::path& scratch() {
  static const std::filesystem::path p = [] {
    const char* dir = std::getenv("TMPDIR");
    return std::filesystem::path(dir && *dir ? dir : "/tmp") /
           ("persona-fuzz-" + std::to_string(::getpid()) + ".persona-ws");
  }();
  return p;
}

void removeScratch() {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm", "-journal"})
    std::filesystem::remove(scratch().string() + suffix, ec);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  removeScratch();
  {
    std::ofstream out(scratch(), std::ios::binary);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  persona::fuzz::run([&] {
    persona::Workspace ws = persona::Workspace::open(scratch(), "fuzz");
    ws.sources();
    ws.database();
    ws.workFolder();
    ws.canUndo();
    ws.canRedo();
    ws.undoStack();
    ws.redoStack();
    for (const persona::Edit& e : ws.edits()) ws.edit(e.id);
    ws.reviews();
    ws.corrections();
    ws.checkIntegrity();
  });
  removeScratch();
  return 0;
}
