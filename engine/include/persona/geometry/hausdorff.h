#pragma once
// Modified Hausdorff distance (Dubuisson & Jain, thesis §3.7).
#include "persona/core/landmarks.h"

namespace persona {

// Directed: mean over a in A of min over b in B of ‖a − b‖. Empty sets: InvalidArgument.
double modifiedHausdorffDirected(const Points3& a, const Points3& b);
// Symmetric: max(H(A,B), H(B,A)).
double modifiedHausdorff(const Points3& a, const Points3& b);
double modifiedHausdorffDirected(const Points2& a, const Points2& b);
double modifiedHausdorff(const Points2& a, const Points2& b);

}  // namespace persona
