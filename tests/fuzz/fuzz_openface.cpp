// OpenFace CSV (parseOpenFace, the body of importOpenFace), with and without an image size and
// frame rate from the command line; the imported track must survive the track writer and reader.
#include "track_round_trip.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return persona::fuzz::importMustReread(
      data, size, [](const std::string& in, const persona::ImportOptions& o) {
        return persona::parseOpenFace(in, "fuzz.openface", o);
      });
}
