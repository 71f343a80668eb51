#pragma once
// MPEG-4 facial animation parameters (FAPs) of the dense per-frame masks, as the FAP text
// file that MPEG-4 face players (XFace and others) read. FAPUs are measured on the Persona's
// neutral mask; each supported FAP is one feature point's displacement from the neutral along
// one axis, in its unit. The feature points, the FAP table and the file layout are in
// docs/formats.md ("MPEG-4 facial animation").
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "persona/core/landmarks.h"
#include "persona/persona/drive.h"

namespace persona {

// Facial animation parameter units: the neutral face's distances (mm); one unit is X0 / 1024.
struct Fapu {
  double es0 = 0, ens0 = 0, mns0 = 0, mw0 = 0, irisd0 = 0;
};
// DataError naming the distance when one is not positive (not an upright face).
Fapu fapuOf(const Points3& neutralMask);

enum class FapUnit { ES, ENS, MNS, MW, IRISD };
std::string_view toString(FapUnit u);  // "ES", "ENS", "MNS", "MW", "IRISD"

// One supported FAP: the MPEG-4 number and name, the feature point it moves, the axis of the
// mask frame (0 x to the face's left, 1 y up, 2 z towards the viewer), the sign of its
// positive direction on that axis, and its unit.
struct FapDefinition {
  int number = 0;
  std::string_view name, featurePoint;
  int axis = 0;
  int sign = 1;
  FapUnit unit = FapUnit::MNS;
};
// In FAP number order.
const std::vector<FapDefinition>& supportedFaps();

// A feature point ("2.1", "3.5") on a 95-vertex mask: the vertex carrying that MPEG-4 name in
// the standard mask's sidecar, or, for the points no vertex carries, the mean of the vertices
// that bound it (docs/formats.md). InvalidArgument for a point the exporter does not know.
Point3 featurePoint(const Points3& mask, std::string_view name);

// The supported FAPs' values (supportedFaps() order) of one face mask, rounded to whole units.
std::vector<int> fapValues(const Points3& face, const Points3& neutral, const Fapu& fapu);

// The frame rate the FAP file gives: the track's, or when it did not record one the mean rate
// of the frames' times and indices; DataError when neither is known.
double fapFrameRate(const DriveResult& keys);

// The FAP text file of the dense frames: header "2.1 NAME FPS FRAMES", comment lines (FAPUs,
// the FAPs given), then per frame a line of 68 0/1 flags and a line with the video frame
// index and the values of the flagged FAPs.
std::string serializeFap(const std::vector<DenseFrame>& dense, const Points3& neutral, double fps,
                         const std::string& name);

}  // namespace persona
