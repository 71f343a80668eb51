// Tracker calibration JSON (parseCalibration, the body of readCalibration), then what
// `calibrate-track` does with it: the calibration's own reference shape, and a one-frame track
// of it made by the calibration's tracker, put through the map. The parsed calibration must
// also write back into a file that reads again.
#include "fuzz_support.h"
#include "persona/track/calibration.h"
#include "round_trip.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return persona::fuzz::run([&] {
    const persona::TrackerCalibration c =
        persona::parseCalibration(persona::fuzz::bytes(data, size), "fuzz.calibration.json");
    persona::fuzz::mustReread(
        persona::serializeCalibration(c), "tracker calibration JSON",
        [](const std::string& t) { persona::parseCalibration(t, "reread.calibration.json"); });
    persona::Track track;
    track.tracker = c.tracker;
    track.video = {"fuzz.avi", 25.0, 640, 480, 1};
    persona::FaceTrack face;
    persona::TrackFrame frame;
    frame.success = true;
    frame.confidence = 1.0;
    for (const auto& p : c.reference) frame.points.push_back(100.0 * p + persona::Point2(320, 240));
    face.frames.push_back(frame);
    track.faces.push_back(face);
    persona::calibrateTrack(track, c);
  });
}
