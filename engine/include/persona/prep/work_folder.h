#pragma once
// Reading and writing preprocessing results (format "persona-prep", version 1) and the
// work folder that holds them. Layout: see scan_result.h.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "persona/core/progress.h"
#include "persona/prep/scan_result.h"

namespace persona {

std::string serializeScanResult(const ScanResult& r);
// FormatError naming the file and the field for malformed content; VersionError for a
// file written by a newer version.
ScanResult parseScanResult(const std::string& json, const std::string& fileNameForErrors);
ScanResult readScanResult(const std::filesystem::path& path);
void writeScanResult(const std::filesystem::path& path, const ScanResult& r);

// What a work folder's summary.json says of the run that wrote it.
enum class WorkState {
  Missing,    // no summary.json (scan files written by other means, e.g. the studio)
  Running,    // prep started and never finished: killed, or still running
  Cancelled,  // prep was cancelled; the scans not run are listed in summary.json
  Complete,   // prep ran over every scan
};
std::string_view toString(WorkState s);

class WorkFolder {
 public:
  explicit WorkFolder(std::filesystem::path root) : root_(std::move(root)) {}
  const std::filesystem::path& root() const { return root_; }
  std::filesystem::path scanFile(const ScanId& id) const;
  std::filesystem::path summaryFile() const { return root_ / "summary.json"; }
  // From summary.json ("state"; a summary without it, from before that key, is complete
  // unless "cancelled"). FormatError naming the file when it cannot be read as a summary.
  WorkState state() const;
  // Every result file below scans/, sorted by scan id. Unreadable files are reported in
  // 'errors' (one line each, naming the file) and left out.
  std::vector<ScanResult> loadAll(std::vector<std::string>* errors = nullptr,
                                  const Progress& progress = {}) const;

 private:
  std::filesystem::path root_;
};

}  // namespace persona
