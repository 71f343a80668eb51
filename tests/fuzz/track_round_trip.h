#pragma once
// A track that a reader or an importer produced is what `persona import` / `persona track`
// write: the track reader must accept it again.
#include "persona/track/track.h"
#include "round_trip.h"

namespace persona::fuzz {

inline void trackMustReread(const Track& t) {
  mustReread(serializeTrack(t), "track JSON",
             [](const std::string& text) { parseTrack(text, "reread.track.json"); });
}

}  // namespace persona::fuzz
