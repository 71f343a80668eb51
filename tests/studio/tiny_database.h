#pragma once
// A small synthetic scan database written with the engine's own writers, for the studio's
// GUI tests and load benchmark: an ellipsoidal face with a nose, holes (a dropout beside
// the nose and an open mouth inside the landmarks' hull, one on the forehead outside it),
// a colour photo whose pixels agree with the grid's U, V, the 22 hand landmarks (.lm2,
// .lm3), the tracker's 68 points (.pts) and, for preprocessed subjects, a work-folder
// ScanResult with 68 landmarks, 16 contour points and a control mask.
#include <filesystem>
#include <string>
#include <vector>

#include "persona/core/landmarks.h"

namespace tiny {

struct Options {
  double cell = 2.5;         // grid spacing in mm (0.75 gives ~42,000 surface points)
  double pixelsPerMm = 2.0;  // photo resolution
  int subjects = 2;
  int preprocessedSubjects = 1;  // subjects 1..n get a ScanResult in the work folder
  std::vector<std::string> codes = {"N_N_0", "LFAU_12_0", "E_HAPPY_0"};
};

// Writes the database below 'db' (bsNNN/<stem>.*) and results below 'work' (may be empty).
// Returns the stems written, sorted.
std::vector<std::string> write(const std::filesystem::path& db, const std::filesystem::path& work,
                               const Options& options = {});

// The face surface z(x, y) of subject s, or NaN outside the face.
double surfaceZ(double x, double y, int subject);

}  // namespace tiny
