// .lm2 and .lm3 landmark files (parseLm2 / parseLm3, the bodies of readLm2 / readLm3): every
// input goes to both readers; what one accepts is formatted and must read back.
#include "fuzz_support.h"
#include "persona/scan/bosphorus.h"
#include "round_trip.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string in = persona::fuzz::bytes(data, size);
  persona::fuzz::run([&] {
    const persona::Bosphorus2 lm2 = persona::parseLm2(in, "fuzz.lm2");
    persona::fuzz::mustReread(persona::formatLm2(lm2), ".lm2",
                              [](const std::string& t) { persona::parseLm2(t, "reread.lm2"); });
  });
  return persona::fuzz::run([&] {
    const persona::Lm3File lm3 = persona::parseLm3(in, "fuzz.lm3");
    persona::fuzz::mustReread(persona::formatLm3(lm3), ".lm3",
                              [](const std::string& t) { persona::parseLm3(t, "reread.lm3"); });
  });
}
