// face-api JSON (parseFaceApi, the body of importFaceApi), with and without an image size and frame
// rate from the command line; the imported track must survive the track writer and reader.
#include "fuzz_support.h"
#include "persona/track/importers.h"
#include "track_round_trip.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string in = persona::fuzz::bytes(data, size);
  persona::ImportOptions given;
  given.fps = 25.0;
  given.width = 640;
  given.height = 480;
  for (const persona::ImportOptions& o : {persona::ImportOptions{}, given})
    persona::fuzz::run(
        [&] { persona::fuzz::trackMustReread(persona::parseFaceApi(in, "fuzz.faceapi", o)); });
  return 0;
}
