#pragma once
// File helpers with the project's error conventions. Saves are atomic: the content goes
// to a temporary file beside the target, is flushed, then renamed over it, so a crash
// never leaves a half-written file under the real name.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace persona {

// The one place data files are read, and the guard against hostile ones: only regular files
// are opened (a directory, FIFO, socket or device given as a data file is an IoError naming
// it, so a reader can never block on a pipe or stream /dev/zero until memory runs out), and
// a file larger than `maxBytes`, the most its format allows, is a FormatError naming it.
// .pts, .lm2, .lm3, lists of file names, plugin manifests:
inline constexpr std::uintmax_t kMaxLandmarkFileBytes = std::uintmax_t{16} << 20;
// models, per-scan prep results, summaries:
inline constexpr std::uintmax_t kMaxModelFileBytes = std::uintmax_t{256} << 20;
// scans, images, tracks, importer inputs:
inline constexpr std::uintmax_t kMaxDataFileBytes = std::uintmax_t{2} << 30;
std::string readTextFile(const std::filesystem::path& path,
                         std::uintmax_t maxBytes = kMaxDataFileBytes);
std::string readBinaryFile(const std::filesystem::path& path,
                           std::uintmax_t maxBytes = kMaxDataFileBytes);
// IoError naming the path unless it is an existing regular file (symbolic links followed),
// for files opened by other libraries (videos through OpenCV).
void requireRegularFile(const std::filesystem::path& path);
// A file name read from a file (the photo named in a .bnt header, a line of a list file),
// resolved inside `folder`: FormatError naming `file` and `field` when it is empty, absolute
// or leads out of the folder ("../../etc/passwd").
std::filesystem::path resolveInside(const std::filesystem::path& folder, const std::string& name,
                                    const std::string& file, const std::string& field);
void writeFileAtomic(const std::filesystem::path& path, std::string_view bytes);
// Creates the directory and its parents; IoError naming it on failure.
void ensureDirectory(const std::filesystem::path& dir);

// Looks up a file compiled into the engine from resources/ (e.g. "masks/standard_mask.json").
// Throws InvalidArgument naming the resource when it does not exist.
std::string_view resource(const std::string& name);

}  // namespace persona
