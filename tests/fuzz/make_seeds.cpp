// Seed inputs for the fuzz targets that `persona` itself cannot write small enough:
//   fuzz_make_seeds workspace OUT            a workspace with sources and edits of every kind,
//                                            undone and redone ones among them
//   fuzz_make_seeds crop-bnt IN OUT ROWS COLS the centre ROWS x COLS cells of a .bnt
//   fuzz_make_seeds shrink-model IN OUT      the model with its smallest component only
//   fuzz_make_seeds calibration OUT          a tracker calibration (the tests' fitted one, its
//                                            map rounded to 3 decimals so the seed stays small)
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>

#include "../support/calibration_fixture.h"
#include "persona/learn/model.h"
#include "persona/scan/bosphorus.h"
#include "persona/workspace/workspace.h"

namespace {
void makeWorkspace(const std::string& out) {
  persona::Workspace ws = persona::Workspace::create(out, "seed");
  ws.addSource(persona::SourceKind::Database, "/data/db");
  ws.addSource(persona::SourceKind::WorkFolder, "/data/work");
  ws.addSource(persona::SourceKind::Model, "/data/model.json");
  const std::string scan = "bs001_LFAU_12L_0";
  ws.moveLandmark(scan, 30, persona::Point3(1.5, -2.0, 80.0), persona::Point3(1.0, -2.0, 79.0),
                  persona::Point3(1.0, -2.0, 79.0));
  ws.moveContourPoint(scan, 3, persona::Point3(-40.0, 10.0, 60.0), std::nullopt, std::nullopt);
  ws.decide(scan, false, "blurred photo");
  ws.undo();
  ws.redo();
  ws.addNote(scan, "left brow looks off");
  ws.decide("bs002_N_N_0", true);
  ws.resetToAutomatic("bs002_N_N_0");
  ws.undo();
}

void cropBnt(const std::string& in, const std::string& out, int rows, int cols) {
  const persona::BntGrid g = persona::readBnt(in);
  persona::BntGrid c;
  c.rows = std::min(rows, g.rows);
  c.cols = std::min(cols, g.cols);
  c.zmin = g.zmin;
  c.imageName = g.imageName;
  const int r0 = (g.rows - c.rows) / 2, c0 = (g.cols - c.cols) / 2;
  for (int r = 0; r < c.rows; ++r)
    for (int k = 0; k < c.cols; ++k) {
      const std::size_t i = g.index(r0 + r, c0 + k);
      c.x.push_back(g.x[i]);
      c.y.push_back(g.y[i]);
      c.z.push_back(g.z[i]);
      c.u.push_back(g.u[i]);
      c.v.push_back(g.v[i]);
    }
  persona::writeBnt(out, c);
}

void makeCalibration(const std::string& out) {
  persona::TrackerCalibration c = persona::test::fakeTrackerCalibration("faceapi");
  const auto round3 = [](double v) { return std::round(v * 1000) / 1000; };
  c.map = c.map.unaryExpr(round3);
  c.inputMean = c.inputMean.unaryExpr(round3);
  c.outputMean = c.outputMean.unaryExpr(round3);
  persona::writeCalibration(out, c);
}

void shrinkModel(const std::string& in, const std::string& out) {
  persona::Model m = persona::readModel(in);
  if (m.components.empty()) throw std::runtime_error(in + ": no component");
  std::size_t smallest = 0, size = SIZE_MAX;
  for (std::size_t k = 0; k < m.components.size(); ++k) {
    std::size_t s = 0;
    for (const auto& text : m.components[k].classifier.models) s += text.size();
    if (s < size) size = s, smallest = k;
  }
  m.components = {m.components[smallest]};
  persona::writeModel(out, m);
}
}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string what = argc > 1 ? argv[1] : "";
    if (what == "workspace" && argc == 3) {
      makeWorkspace(argv[2]);
      return 0;
    }
    if (what == "calibration" && argc == 3) {
      makeCalibration(argv[2]);
      return 0;
    }
    if (what == "crop-bnt" && argc == 6) {
      cropBnt(argv[2], argv[3], std::stoi(argv[4]), std::stoi(argv[5]));
      return 0;
    }
    if (what == "shrink-model" && argc == 4) {
      shrinkModel(argv[2], argv[3]);
      return 0;
    }
    std::fprintf(stderr,
                 "usage: fuzz_make_seeds workspace OUT | crop-bnt IN OUT ROWS COLS | "
                 "shrink-model IN OUT | calibration OUT\n");
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_make_seeds: %s\n", e.what());
    return 3;
  }
}
