#pragma once
// Options shared by the subcommands that run a tracker plugin (track, bench track).
#include <CLI/CLI.hpp>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "persona/track/corrections.h"
#include "persona/track/filter.h"
#include "persona/track/follow.h"
#include "persona/track/plugin.h"
#include "persona/track/track_video.h"

namespace persona::cli {

struct PluginChoice {
  std::string name = "faceapi";
  std::vector<std::string> dirs;      // --plugins DIR (repeatable)
  std::vector<std::string> settings;  // --set KEY=VALUE (repeatable)
  double timeout = 0;                 // --timeout seconds per frame (0: the manifest's)
};

void addPluginOptions(CLI::App* sub, PluginChoice& choice);
// The engine's TrackerChoice of the options; InvalidArgument for a bad --set.
TrackerChoice trackerChoice(const PluginChoice& choice);
// Finds and starts the plugin (persona::startTracker); InvalidArgument for a bad --set,
// PluginError if it fails. `photos`: it will track still photos, so the manifest's
// photo_settings apply under --set.
std::unique_ptr<TrackerProcess> startPlugin(const PluginChoice& choice,
                                            std::shared_ptr<std::atomic<bool>> cancel = nullptr,
                                            bool photos = false);
// --smooth, --min-cutoff, --beta: one-euro smoothing applied on the fly.
void addSmoothingOptions(CLI::App* sub, bool& smooth, OneEuroOptions& filter,
                         const std::string& what);
// "largest", "identity" or "box=x,y,w,h" into options; InvalidArgument otherwise.
void parseFaceChoice(const std::string& text, TrackOptions& options);
// --falloff (correct-track, build, drive): -1 when not given (the corrections file's).
void addFalloffOption(CLI::App* sub, int& falloff);
// --corrections and --falloff of build and drive.
void addCorrectionOptions(CLI::App* sub, std::string& corrections, int& falloff);
// The corrections file with --falloff applied, nothing without --corrections
// (InvalidArgument for --falloff alone).
std::optional<TrackCorrections> correctionsOption(const std::string& file, int falloff);

}  // namespace persona::cli
