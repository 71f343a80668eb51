// .bnt depth grids (parseBnt, the body of readBnt). The format has no slack: an accepted file
// is written back byte for byte by serializeBnt.
#include <cstdio>
#include <cstdlib>

#include "fuzz_support.h"
#include "persona/scan/bosphorus.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return persona::fuzz::run([&] {
    const std::string in = persona::fuzz::bytes(data, size);
    const persona::BntGrid grid = persona::parseBnt(in, "fuzz.bnt");
    if (persona::serializeBnt(grid) != in) {
      std::fprintf(stderr, "persona-fuzz: serializeBnt(parseBnt(x)) != x\n");
      std::abort();
    }
  });
}
