#include "track_options.h"

#include "persona/core/error.h"
#include "persona/core/text.h"

namespace persona::cli {

void addPluginOptions(CLI::App* sub, PluginChoice& c) {
  sub->add_option("--plugin", c.name, "Tracker plugin to run (a plugins/<name>/plugin.json)")
      ->capture_default_str();
  sub->add_option("--plugins", c.dirs,
                  "Extra folder to search for plugins (also PERSONA_PLUGIN_PATH)");
  sub->add_option("--set", c.settings,
                  "Plugin setting KEY=VALUE (faceapi: detector=tiny|ssd, "
                  "detector_size=416, min_score=0.4; human: min_score=0.3, max_faces=5, "
                  "iris=true, rotation=true)");
  sub->add_option("--timeout", c.timeout, "Seconds a plugin may take per frame (0: its manifest's)")
      ->check(CLI::NonNegativeNumber);
}

std::unique_ptr<TrackerProcess> startPlugin(const PluginChoice& c,
                                            std::shared_ptr<std::atomic<bool>> cancel,
                                            bool photos) {
  TrackerChoice t = trackerChoice(c);
  t.photos = photos;
  return startTracker(t, std::move(cancel));
}

TrackerChoice trackerChoice(const PluginChoice& c) {
  TrackerChoice t;
  t.name = c.name;
  t.dirs.assign(c.dirs.begin(), c.dirs.end());
  t.timeout = c.timeout;
  for (const auto& kv : c.settings) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InvalidArgument("expected KEY=VALUE, got '" + kv + "'", {}, -1, "--set");
    t.settings[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  return t;
}

void addSmoothingOptions(CLI::App* sub, bool& smooth, OneEuroOptions& f, const std::string& what) {
  sub->add_flag("--smooth", smooth,
                what + " one-euro smoothed points (the track file is not changed)");
  sub->add_option("--min-cutoff", f.minCutoff, "One-euro minimum cutoff (Hz; lower: smoother)")
      ->capture_default_str();
  sub->add_option("--beta", f.beta, "One-euro speed coefficient (higher: less lag)")
      ->capture_default_str();
}

void parseFaceChoice(const std::string& s, TrackOptions& o) {
  if (s == "largest") {
    o.choice = FaceChoice::Largest;
  } else if (s == "identity") {
    o.choice = FaceChoice::Identity;
  } else if (s.rfind("box=", 0) == 0) {
    const auto parts = text::split(std::string_view(s).substr(4), ',');
    double v[4];
    bool ok = parts.size() == 4;
    for (std::size_t i = 0; ok && i < 4; ++i) {
      const auto d = text::toDouble(parts[i]);
      ok = d.has_value();
      if (ok) v[i] = *d;
    }
    if (!ok || v[2] <= 0 || v[3] <= 0)
      throw InvalidArgument(
          "expected box=x,y,w,h with a positive width and height, got '" + s + "'", {}, -1,
          "--face");
    o.choice = FaceChoice::NearestBox;
    o.box = {v[0], v[1], v[2], v[3]};
  } else {
    throw InvalidArgument("expected largest, identity or box=x,y,w,h, got '" + s + "'", {}, -1,
                          "--face");
  }
}

void addFalloffOption(CLI::App* sub, int& falloff) {
  sub->add_option("--falloff", falloff,
                  "Frames over which a correction fades out beyond its first and last keyframe "
                  "(default: the corrections file's, else " +
                      std::to_string(TrackCorrections::kDefaultFalloff) + ")")
      ->check(CLI::NonNegativeNumber);
}

void addCorrectionOptions(CLI::App* sub, std::string& corrections, int& falloff) {
  sub->add_option("--corrections", corrections,
                  "Landmark corrections to apply to the track before everything else "
                  "(persona-track-corrections, as correct-track applies them)")
      ->check(CLI::ExistingFile);
  addFalloffOption(sub, falloff);
}

std::optional<TrackCorrections> correctionsOption(const std::string& file, int falloff) {
  if (file.empty()) {
    if (falloff >= 0) throw InvalidArgument("--falloff needs --corrections");
    return std::nullopt;
  }
  TrackCorrections c = readCorrections(file);
  if (falloff >= 0) c.falloff = falloff;
  return c;
}

}  // namespace persona::cli
