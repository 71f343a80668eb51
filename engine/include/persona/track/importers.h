#pragma once
// Importers: landmark tracks written by other trackers, turned into persona tracks with
// the 68 iBUG points. Formats are described in README.md ("Track importers"). Errors name
// the file, the line and the column (CSV) or the JSON field at fault.
#include <filesystem>
#include <string>
#include <vector>

#include "persona/track/track.h"

namespace persona {

enum class ImportKind { OpenFace, MediaPipe, Pts, FaceApi };
// "openface", "mediapipe", "pts", "faceapi"; InvalidArgument for anything else.
ImportKind importKindFromName(const std::string& name);
std::string_view importKindName(ImportKind kind);

struct ImportOptions {
  // Frame rate for formats that do not carry time (pts) or as a fallback; 0: derive from
  // the timestamps when the file has them, else 30.
  double fps = 0.0;
  // Image size for formats with normalised coordinates (MediaPipe); when given it wins over
  // the size the file states. 0: the file must say it.
  int width = 0;
  int height = 0;
};

// OpenFace 2.x FeatureExtraction CSV (", " separated, header row; frame numbers 1-based).
Track importOpenFace(const std::filesystem::path& csv, const ImportOptions& options = {});
Track parseOpenFace(const std::string& text, const std::string& file,
                    const ImportOptions& options = {});

// MediaPipe Face Landmarker results as JSON (see README.md): normalised 478 (or 468)
// landmarks per face per frame, mapped to iBUG 68 with mediapipeToIbug().
Track importMediaPipe(const std::filesystem::path& json, const ImportOptions& options = {});
Track parseMediaPipe(const std::string& text, const std::string& file,
                     const ImportOptions& options = {});
// The MediaPipe Face Mesh index used for each iBUG point (68 entries).
const std::vector<int>& mediapipeToIbug();
// The 68 iBUG points of a MediaPipe face mesh (478 or 468 points, MediaPipe's numbering)
// by that map; InvalidArgument for another number of points.
Points2 ibugFromMediaPipe(const Points2& mesh);

// ibug .pts sequence: the files in order, one frame each (frame index = position).
Track importPtsSequence(const std::vector<std::filesystem::path>& files,
                        const ImportOptions& options = {});
// A folder (its *.pts files, in natural name order) or a text file listing one .pts path
// per line (relative paths are relative to the list's folder).
std::vector<std::filesystem::path> listPtsSequence(const std::filesystem::path& folderOrList);

// face-api JSON: the results of face-api's detectAllFaces().withFaceLandmarks() per frame.
Track importFaceApi(const std::filesystem::path& json, const ImportOptions& options = {});
Track parseFaceApi(const std::string& text, const std::string& file,
                   const ImportOptions& options = {});

// Dispatch on kind; for Pts, `path` is a folder or list (see listPtsSequence).
Track importTrack(ImportKind kind, const std::filesystem::path& path,
                  const ImportOptions& options = {});

}  // namespace persona
