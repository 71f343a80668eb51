#include "persona/avatar/default_avatar.h"

#include <algorithm>

#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/paths.h"
#include "persona/mask/mask_topology.h"

namespace persona::avatar {

std::pair<Avatar, Binding> makeParametricAvatar(const synth::HeadMeshOptions& options,
                                                const std::string& meshFileName) {
  const synth::HeadMesh h = synth::parametricHead(options);
  Avatar a;
  a.name = meshFileName;
  a.vertices = h.vertices;
  a.triangles = h.triangles;
  a.colours = h.colours;
  Binding b;
  b.mesh = meshFileName;
  b.meshVertexCount = a.vertexCount();
  const MaskTopology& k0 = MaskTopology::standard();
  Points3 from, to;
  for (int i : MaskTopology::kStablePoints) {
    from.push_back(k0.neutral()[static_cast<std::size_t>(i)]);
    to.push_back(h.mask[static_cast<std::size_t>(i)]);
  }
  b.avatarFromMask = procrustes(from, to).to_from_from;
  for (const auto& p : h.mask) {
    Binding::Control c;
    c.position = p;
    b.controls.push_back(c);
  }
  b.rigid = h.rigid;
  return {std::move(a), std::move(b)};
}

std::filesystem::path defaultAvatarMesh() {
  std::vector<std::filesystem::path> tried;
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    tried.push_back(exe.parent_path().parent_path() / "share" / "persona" / "avatars" /
                    "default.ply");
#if defined(PERSONA_SOURCE_RESOURCES_DIR) && defined(PERSONA_BUILD_TREE_DIR)
    if (isWithinDirectory(exe, PERSONA_BUILD_TREE_DIR))
      tried.push_back(std::filesystem::path(PERSONA_SOURCE_RESOURCES_DIR) / "avatars" /
                      "default.ply");
#endif
  }
  for (const auto& p : tried)
    if (std::filesystem::is_regular_file(p, ec)) return p;
  throw IoError(
      "the default avatar is not installed (looked for " +
      (tried.empty() ? std::string("share/persona/avatars/default.ply") : tried.front().string()) +
      "); name an avatar mesh");
}

std::filesystem::path bindingPathFor(const std::filesystem::path& mesh) {
  return mesh.parent_path() / (mesh.stem().string() + ".binding.json");
}

BoundAvatar loadBoundAvatar(const std::filesystem::path& mesh,
                            const std::filesystem::path& binding) {
  BoundAvatar b;
  const std::filesystem::path m = mesh.empty() ? defaultAvatarMesh() : mesh;
  const std::filesystem::path f = binding.empty() ? bindingPathFor(m) : binding;
  b.meshPath = m.string();
  b.bindingPath = f.string();
  b.avatar = loadAvatar(m);
  b.binding = readBinding(f);
  checkBinding(b.avatar, b.binding, b.bindingPath);
  return b;
}

}  // namespace persona::avatar
