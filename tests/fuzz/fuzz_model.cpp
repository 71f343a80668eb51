// Model JSON (parseModel, the body of readModel), then what `persona classify` does with a
// model: load the stored OpenCV classifiers (FrameClassifier) and classify one frame (the
// model's own reference shape, as image pixels). The parsed model must also write back into
// a file that reads again.
#include "fuzz_support.h"
#include "persona/learn/model.h"
#include "round_trip.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return persona::fuzz::run([&] {
    const persona::Model m =
        persona::parseModel(persona::fuzz::bytes(data, size), "fuzz.model.json");
    persona::fuzz::mustReread(persona::serializeModel(m), "model JSON", [](const std::string& t) {
      persona::parseModel(t, "reread.model.json");
    });
    const persona::FrameClassifier classifier(m, "fuzz.model.json");
    persona::Points2 pixels;
    for (const auto& p : m.reference) pixels.emplace_back(p.x(), -p.y());
    classifier.classifyImage(pixels, pixels);
  });
}
