#pragma once
// The avatar subcommands (avatar-make, avatar-bind, avatar-render, preview, bench preview),
// registered after allCommands() in main.cpp.
#include <vector>

#include "common.h"

namespace persona::cli {

void registerAvatar(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands);
void registerPreview(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands);
void registerBenchPreview(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands);

inline std::vector<Registrar> avatarCommands() {
  return {&registerAvatar, &registerPreview, &registerBenchPreview};
}

}  // namespace persona::cli
