#pragma once
// The synthetic FACS scan generator: writes a database in the Bosphorus formats (and
// naming) so that everything downstream runs through the real readers.
//
// Each subject is a parametric 3D face (identity: proportions, lip thickness, mouth and eye
// size, brow mobility, skin tones) rigged with FACS action units as displacement fields
// (a blendshape basis per AU and side). A scan applies the class's AUs with per-subject
// intensity, style and asymmetry plus small leakage of other AUs, then renders
//  - the depth grid (.bnt, ~0.85 mm cells) by z-buffered rasterisation, with scanner holes on
//    steep surfaces, inside an open mouth, in the eyes and as random dropouts;
//  - a photo (.png) from a near-frontal camera whose pixels agree with the grid's U, V;
//  - the 22 hand landmarks (.lm2 pixels, .lm3 mm) with annotator noise, some files missing
//    a few labels, some .lm3 with the '*' info header;
//  - the 68 iBUG image landmarks a tracker would report (.pts) with configurable noise;
//  - ground truth (<stem>.truth.json, see docs in README.md).
// Deterministic for a seed: every scan draws from its own stream derived from
// (seed, subject, scan), so output bytes do not depend on threads.
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "persona/core/image.h"
#include "persona/core/landmarks.h"
#include "persona/core/progress.h"
#include "persona/scan/bosphorus.h"

namespace persona {

// Photo framing. Bosphorus: as tight as the real database's photos (forehead to chin, the
// cheeks cut at the sides: jaw points 0-2 and 14-16 fall outside the photo and the scanned
// area on most scans); the scanner sees only what the camera sees, so grid cells outside the
// photo are holes. Wide: the whole head with margins (the generator before real scans).
enum class SynthCrop { Bosphorus, Wide };
std::string_view toString(SynthCrop c);             // "bosphorus", "wide"
SynthCrop synthCropFromString(std::string_view s);  // InvalidArgument for anything else

struct SynthOptions {
  int subjects = 105;
  std::uint64_t seed = 1;
  double ptsNoise = 1.0;     // px, sd of the tracker noise in .pts files
  double handNoise2D = 1.0;  // px, sd of annotator noise in .lm2
  double handNoise3D = 0.6;  // mm, sd of annotator noise in .lm3
  double cellSize = 0.85;    // mm between grid cells
  int imageWidth = 480;
  int imageHeight = 600;
  SynthCrop crop = SynthCrop::Wide;
  // Sd in degrees of a per-scan head rotation about the neck, as real subjects sit: yaw and
  // pitch this much, roll 0.6 of it (not for YR scans, which have their own yaw). 0: none.
  double headRotation = 0.0;  // `--crop bosphorus` studies use 2
  // Scanner depth noise on measured cells, mm: white noise of this sd plus horizontal
  // structured-light banding of half its amplitude (period 3.5 mm along y). 0: none.
  double depthNoise = 0.0;            // `--crop bosphorus` studies use 0.15
  double dropoutRate = 0.002;         // fraction of isolated random hole cells
  double missingLandmarkRate = 0.04;  // probability that a landmark file lacks labels
  bool excludedScans = true;          // one YR and one O scan per subject (readers must skip them)
  int pngCompression = 1;
  unsigned threads = 0;

  // Throws InvalidArgument naming the option.
  void check() const;
};

// The scans generated for every subject, in order: "N" twice, the emotions, the lower-
// and upper-face AUs, two combined-AU scans, and (excludedScans) YR_R10 and O_EYE.
std::vector<ScanId> scanPlan(int subject, const SynthOptions& options);

struct SyntheticScan {
  ScanId id;
  BntGrid grid;
  RgbImage image;
  Bosphorus2 lm2;
  Lm3File lm3;
  Points2 pts;                            // with tracker noise
  Points2 truthImage;                     // 68 iBUG, noise-free pixels
  Points3 truthLandmarks;                 // 68 iBUG on the surface, scan frame
  Points3 truthBosphorus;                 // 22, noise-free
  std::map<std::string, double> actions;  // "AU12L" → intensity applied
};

// Where a generated scan's truth file is: <stem>.truth.json beside its .bnt (or .png, or
// .lm2); empty when the listing found none of them.
std::filesystem::path truthFileOf(const ScanFiles& scan);
// The noise-free 68 image points of a generated scan's truth file (<stem>.truth.json,
// "landmarks_image"); FormatError naming the file and field otherwise.
Points2 readTruthImageLandmarks(const std::filesystem::path& truthFile);

// One scan, in memory (what generateDatabase writes).
SyntheticScan generateScan(const SynthOptions& options, const ScanId& id);

struct SynthSummary {
  int subjects = 0;
  int scans = 0;
  double seconds = 0.0;
};

// Writes DIR/bsNNN/<stem>.{bnt,lm2,lm3,png,pts,truth.json} and DIR/database.json.
SynthSummary generateDatabase(const std::filesystem::path& dir, const SynthOptions& options,
                              const Progress& progress = {});

}  // namespace persona
