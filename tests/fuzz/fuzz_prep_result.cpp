// Per-scan preprocessing results (parseScanResult, the body of readScanResult, which
// `persona train` and the studio read from a work folder), written back and read again.
#include "fuzz_support.h"
#include "persona/prep/work_folder.h"
#include "round_trip.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return persona::fuzz::run([&] {
    const persona::ScanResult r =
        persona::parseScanResult(persona::fuzz::bytes(data, size), "fuzz.json");
    persona::fuzz::mustReread(
        persona::serializeScanResult(r), "scan result",
        [](const std::string& t) { persona::parseScanResult(t, "reread.json"); });
  });
}
