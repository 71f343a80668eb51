#pragma once
// Temporal smoothing (one-euro filter, Casiez et al. 2012) and summary measures of
// tracks. Smoothing is applied on demand: stored tracks stay raw.
#include "persona/track/track.h"

namespace persona {

struct OneEuroOptions {
  double minCutoff = 1.0;         // Hz: lower = smoother when still
  double beta = 0.05;             // speed coefficient (per pixel/s): higher = less lag when moving
  double derivativeCutoff = 1.0;  // Hz
  void check() const;             // InvalidArgument when a value is not positive (beta: negative)
};

// Every point coordinate of every face filtered through time. The filter restarts after a
// failed frame or a gap in frame indices; failed frames are left alone.
Track smoothTrack(const Track& track, const OneEuroOptions& options = {});

struct FaceStats {
  int id = 0;
  std::string label;
  int frames = 0;            // frame entries of this face
  int success = 0;           // entries with points
  double successRate = 0.0;  // success / frames (0 when no frames)
  int detected = 0, followed = 0, imported = 0;
  double meanConfidence = 0.0;  // over successful frames
  // Jitter: mean length of the second difference p(t-1) - 2 p(t) + p(t+1) over points and
  // runs of three consecutive successful frames, as a percentage of the inter-ocular
  // distance (outer eye corners 36-45). Noise raises it; smooth motion barely does.
  double jitter = 0.0;
  int jitterSamples = 0;  // number of frame triples behind `jitter`
};

std::vector<FaceStats> trackStats(const Track& track);

}  // namespace persona
