#pragma once
// A track that a reader or an importer produced is what `persona import` / `persona track`
// write: the track reader must accept it again.
#include <cstddef>
#include <cstdint>

#include "fuzz_support.h"
#include "persona/track/importers.h"
#include "persona/track/track.h"
#include "round_trip.h"

namespace persona::fuzz {

inline void trackMustReread(const Track& t) {
  mustReread(serializeTrack(t), "track JSON",
             [](const std::string& text) { parseTrack(text, "reread.track.json"); });
}

// One importer input, imported without and with an image size and frame rate from the
// command line; each imported track must survive the track writer and reader.
template <class Parse>
int importMustReread(const std::uint8_t* data, std::size_t size, Parse parse) {
  const std::string in = bytes(data, size);
  ImportOptions given;
  given.fps = 25.0;
  given.width = 640;
  given.height = 480;
  for (const ImportOptions& o : {ImportOptions{}, given})
    run([&] { trackMustReread(parse(in, o)); });
  return 0;
}

}  // namespace persona::fuzz
