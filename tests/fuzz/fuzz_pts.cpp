// ibug .pts files (parsePts, the body of readPts), with the 68 points every reader of the
// project asks for and with any count; what is accepted is formatted and must read back.
#include "fuzz_support.h"
#include "persona/core/pts.h"
#include "round_trip.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string in = persona::fuzz::bytes(data, size);
  for (int expected : {persona::ibug::kCount, 0})
    persona::fuzz::run([&] {
      const persona::Points2 p = persona::parsePts(in, "fuzz.pts", expected);
      persona::fuzz::mustReread(persona::formatPts(p), ".pts", [&](const std::string& t) {
        persona::parsePts(t, "reread.pts", expected);
      });
    });
  return 0;
}
