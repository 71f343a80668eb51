#include "persona/export/mesh_deformer.h"

#include "persona/core/error.h"

namespace persona {

StandardMaskDeformer::StandardMaskDeformer(Points3 neutral) : neutral_(std::move(neutral)) {
  const std::size_t n = static_cast<std::size_t>(MaskTopology::standard().vertexCount());
  if (neutral_.size() != n)
    throw InvalidArgument("the neutral mask has " + std::to_string(neutral_.size()) +
                          " vertices, the standard mask " + std::to_string(n));
}

const Points3& StandardMaskDeformer::restPositions() const {
  return MaskTopology::standard().neutral();
}

const std::vector<Triangle>& StandardMaskDeformer::triangles() const {
  return MaskTopology::standard().triangles();
}

Points3 StandardMaskDeformer::deform(const Points3& mask) const {
  if (mask.size() != neutral_.size())
    throw InvalidArgument("a mask of " + std::to_string(mask.size()) + " vertices, expected " +
                          std::to_string(neutral_.size()));
  const Points3& k0 = restPositions();
  Points3 out(k0.size());
  for (std::size_t v = 0; v < k0.size(); ++v) out[v] = k0[v] + (mask[v] - neutral_[v]);
  return out;
}

}  // namespace persona
