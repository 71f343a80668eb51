#pragma once
// glTF 2.0 files (.gltf with its buffer embedded as a data URI, or binary .glb) of one
// triangle mesh with named morph targets and an animation of their weights, written through
// the tinygltf library. The scene is generic: a mesh, its targets (per-vertex position and
// normal displacements) and per-frame weights, so that any mesh (the standard control mask,
// an avatar) and any way of making targets can be written. README.md "Exports".
//
// Units and axes are glTF's: metres, +y up, the face looking along +z, +x to the face's left,
// which is the mask frame's orientation (docs/architecture.md, "Frames"); callers scale mm.
#include <filesystem>
#include <string>
#include <vector>

#include "persona/core/landmarks.h"
#include "persona/mask/mask_topology.h"

namespace persona {

struct GltfMorphTarget {
  std::string name;   // written to mesh.extras.targetNames (Blender, three.js read it)
  Points3 positions;  // displacement of every vertex from the base mesh
  Points3 normals;    // displacement of every vertex normal; empty: none written
};

struct GltfAnimation {
  std::string name;
  std::vector<double> times;                 // seconds, strictly increasing
  std::vector<std::vector<double>> weights;  // per time, one weight per morph target
  bool step = false;                         // STEP interpolation instead of LINEAR
};

struct GltfScene {
  std::string name;  // of the node and the mesh
  Points3 positions;
  std::vector<Triangle> triangles;
  Points3 normals;  // unit vertex normals; empty: vertexNormals() of the mesh
  std::vector<GltfMorphTarget> targets;
  std::vector<GltfAnimation> animations;  // each animates the weights of all targets
  std::string copyright;                  // asset.copyright, may be empty
};

enum class GltfContainer { Text, Binary };  // .gltf, .glb
// From the file name's extension: InvalidArgument for anything but .gltf and .glb.
GltfContainer gltfContainerFor(const std::filesystem::path& path);

// Area-weighted vertex normals; a vertex on no triangle (or only on degenerate ones) gets +z.
Points3 vertexNormals(const Points3& positions, const std::vector<Triangle>& triangles);

// InvalidArgument naming the part at fault for an inconsistent scene (a triangle naming a
// missing vertex, a target or weight list of another size, times not increasing, a
// non-finite number).
void checkScene(const GltfScene& scene);
// The file's bytes (checkScene() first).
std::string serializeGltf(const GltfScene& scene, GltfContainer container);
// Atomic; the container from the extension.
void writeGltf(const std::filesystem::path& path, const GltfScene& scene);

}  // namespace persona
