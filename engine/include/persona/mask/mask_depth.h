#pragma once
// A face's whole control mask from its 68 iBUG points in 3D, the way the standard mask K0 is
// made from the mean face (buildStandardMask in mask_topology.h): kept apart from that header
// because only mask construction from a recovered shape needs it.
#include "persona/core/landmarks.h"

namespace persona {

// The standard mask's vertices in 3D: vertices 0..67 the given points, each derived vertex
// x, y by its rule and z from a smooth fit of the 68 depths (a quadratic surface plus a
// regularised thin-plate spline of the residuals, the nose 28..35 left out, the surface
// continued unchanged beyond the points' box). InvalidArgument unless 68 points are given.
Points3 maskFromFace3D(const Points3& face68);

}  // namespace persona
