#include "persona/geometry/hausdorff.h"

#include <algorithm>
#include <limits>

#include "persona/core/error.h"

namespace persona {

namespace {
template <typename Points>
double directed(const Points& a, const Points& b) {
  if (a.empty() || b.empty()) throw InvalidArgument("Hausdorff distance of an empty point set");
  double sum = 0.0;
  for (const auto& p : a) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& q : b) best = std::min(best, (p - q).squaredNorm());
    sum += std::sqrt(best);
  }
  return sum / static_cast<double>(a.size());
}
}  // namespace

double modifiedHausdorffDirected(const Points3& a, const Points3& b) { return directed(a, b); }
double modifiedHausdorff(const Points3& a, const Points3& b) {
  return std::max(directed(a, b), directed(b, a));
}
double modifiedHausdorffDirected(const Points2& a, const Points2& b) { return directed(a, b); }
double modifiedHausdorff(const Points2& a, const Points2& b) {
  return std::max(directed(a, b), directed(b, a));
}

}  // namespace persona
