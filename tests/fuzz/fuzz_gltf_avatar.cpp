// glTF 2.0 as an avatar mesh (parseGltfAvatar, the body of loadAvatar for .gltf and .glb; the
// input is binary when it starts with "glTF", text otherwise; no external file is read from
// memory). An accepted mesh must also write back through the exporters' glTF writer into a
// file that reads again with the same vertices and triangles.
#include <cmath>

#include "fuzz_support.h"
#include "persona/avatar/avatar.h"
#include "persona/export/gltf.h"
#include "round_trip.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return persona::fuzz::run([&] {
    const persona::avatar::Avatar a =
        persona::avatar::parseGltfAvatar(persona::fuzz::bytes(data, size), "fuzz.gltf");
    persona::GltfScene scene;
    scene.name = "fuzz";
    for (Eigen::Index v = 0; v < a.vertices.rows(); ++v) {
      const Eigen::Vector3d m = a.vertices.row(v).transpose() / 1000.0;
      if (!(m.cwiseAbs().maxCoeff() < 1e30)) return;  // beyond float: the writer's range
      scene.positions.push_back(m);
    }
    for (Eigen::Index t = 0; t < a.triangles.rows(); ++t)
      scene.triangles.push_back({a.triangles(t, 0), a.triangles(t, 1), a.triangles(t, 2)});
    for (const auto container : {persona::GltfContainer::Text, persona::GltfContainer::Binary})
      persona::fuzz::mustReread(
          persona::serializeGltf(scene, container), "glTF", [&](const std::string& t) {
            const persona::avatar::Avatar b = persona::avatar::parseGltfAvatar(t, "reread.gltf");
            if (b.vertexCount() != a.vertexCount() || b.triangles.rows() != a.triangles.rows() ||
                b.triangles != a.triangles)
              throw std::runtime_error("another mesh came back");
          });
  });
}
