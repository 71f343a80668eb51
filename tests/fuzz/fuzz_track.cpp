// Persona track JSON (parseTrack, the body of readTrack), then written back and read again.
#include "fuzz_support.h"
#include "track_round_trip.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return persona::fuzz::run([&] {
    const persona::Track t =
        persona::parseTrack(persona::fuzz::bytes(data, size), "fuzz.track.json");
    persona::fuzz::trackMustReread(t);
  });
}
