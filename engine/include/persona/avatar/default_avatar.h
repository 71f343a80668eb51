#pragma once
// The default avatar (resources/avatars/: default.ply + default.binding.json), made by
// `persona avatar-make` from the generator's parametric face (resources/avatars/README.md).
#include <filesystem>
#include <utility>

#include "persona/avatar/avatar.h"
#include "persona/synth/head_mesh.h"

namespace persona::avatar {

// The parametric head as an avatar, and its binding: the controls at the face's own control
// mask (positions on the surface), the similarity fitted on the six stable points.
std::pair<Avatar, Binding> makeParametricAvatar(const synth::HeadMeshOptions& options,
                                                const std::string& meshFileName);

// The shipped default avatar's mesh file: <prefix>/share/persona/avatars/default.ply next to
// an installed program, the source tree's resources/avatars/ for a program run from its build
// tree. IoError when neither exists.
std::filesystem::path defaultAvatarMesh();
// The binding file beside a mesh: "default.ply" → "default.binding.json".
std::filesystem::path bindingPathFor(const std::filesystem::path& mesh);

// An avatar and its checked binding: `mesh` empty means the default avatar, `binding` empty
// the binding file beside the mesh (bindingPathFor). FormatError / IoError naming the file.
struct BoundAvatar {
  Avatar avatar;
  Binding binding;
  std::string meshPath, bindingPath;
};
BoundAvatar loadBoundAvatar(const std::filesystem::path& mesh = {},
                            const std::filesystem::path& binding = {});

}  // namespace persona::avatar
