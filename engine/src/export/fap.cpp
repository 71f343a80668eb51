#include "persona/export/fap.h"

#include <cmath>
#include <cstdio>
#include <map>

#include "persona/core/error.h"
#include "persona/core/version.h"
#include "persona/mask/mask_topology.h"

namespace persona {

std::string_view toString(FapUnit u) {
  switch (u) {
    case FapUnit::ES:
      return "ES";
    case FapUnit::ENS:
      return "ENS";
    case FapUnit::MNS:
      return "MNS";
    case FapUnit::MW:
      return "MW";
    case FapUnit::IRISD:
      return "IRISD";
  }
  return "";
}

namespace {
constexpr int kX = 0, kY = 1, kZ = 2;
constexpr int kFapCount = 68;

// Feature points that no mask vertex carries: the mean of iBUG points around them (eyelid
// middles, pupils as the eye's centre, the outer lips' mid-points between corner and middle).
const std::map<std::string_view, std::vector<int>>& boundedPoints() {
  static const std::map<std::string_view, std::vector<int>> table = {
      {"3.1", {43, 44}},                  // upper eyelid middle, left eye
      {"3.2", {37, 38}},                  // right eye
      {"3.3", {46, 47}},                  // lower eyelid middle, left eye
      {"3.4", {40, 41}},                  // right eye
      {"3.5", {42, 43, 44, 45, 46, 47}},  // left pupil: the eye's centre
      {"3.6", {36, 37, 38, 39, 40, 41}},  // right pupil
      {"8.5", {52, 53}},                  // upper outer lip between middle and left corner
      {"8.6", {49, 50}},                  // right
      {"8.7", {55, 56}},                  // lower outer lip between middle and left corner
      {"8.8", {58, 59}},                  // right
  };
  return table;
}

const std::vector<int>& featureVertices(std::string_view name) {
  static const std::map<std::string, std::vector<int>, std::less<>> table = [] {
    std::map<std::string, std::vector<int>, std::less<>> t;
    const auto& vs = MaskTopology::standard().vertices();
    for (std::size_t i = 0; i < vs.size(); ++i)
      if (!vs[i].mpeg4.empty()) t[vs[i].mpeg4] = {static_cast<int>(i)};
    for (const auto& [fp, around] : boundedPoints()) t.emplace(std::string(fp), around);
    return t;
  }();
  const auto it = table.find(name);
  if (it == table.end())
    throw InvalidArgument("no mask vertex gives MPEG-4 feature point " + std::string(name));
  return it->second;
}

double unitOf(const Fapu& f, FapUnit u) {
  switch (u) {
    case FapUnit::ES:
      return f.es0 / 1024.0;
    case FapUnit::ENS:
      return f.ens0 / 1024.0;
    case FapUnit::MNS:
      return f.mns0 / 1024.0;
    case FapUnit::MW:
      return f.mw0 / 1024.0;
    case FapUnit::IRISD:
      return f.irisd0 / 1024.0;
  }
  return 0.0;
}
}  // namespace

Point3 featurePoint(const Points3& mask, std::string_view name) {
  const std::vector<int>& vs = featureVertices(name);
  Point3 p = Point3::Zero();
  for (int v : vs) p += mask.at(static_cast<std::size_t>(v));
  return p / static_cast<double>(vs.size());
}

Fapu fapuOf(const Points3& n) {
  auto fp = [&](std::string_view name) { return featurePoint(n, name); };
  Fapu f;
  f.es0 = fp("3.5").x() - fp("3.6").x();
  f.ens0 = fp("3.5").y() - fp("9.15").y();
  f.mns0 = fp("9.15").y() - fp("2.2").y();
  f.mw0 = fp("8.3").x() - fp("8.4").x();
  f.irisd0 = fp("3.1").y() - fp("3.3").y();
  const std::pair<const char*, double> all[] = {{"ES0 (pupil distance)", f.es0},
                                                {"ENS0 (eye-nose separation)", f.ens0},
                                                {"MNS0 (mouth-nose separation)", f.mns0},
                                                {"MW0 (mouth width)", f.mw0},
                                                {"IRISD0 (eyelid opening)", f.irisd0}};
  for (const auto& [what, v] : all)
    if (!(v > 0) || !std::isfinite(v))
      throw DataError(std::string("the neutral mask gives FAPU ") + what + " = " +
                      std::to_string(v) + " mm, not positive: not an upright neutral face");
  return f;
}

const std::vector<FapDefinition>& supportedFaps() {
  // MPEG-4 FA (ISO/IEC 14496-2 annex C): number, name, feature point, axis, sign of the
  // positive direction (down = -y, left = +x: the face's own left), unit.
  static const std::vector<FapDefinition> table = {
      {3, "open_jaw", "2.1", kY, -1, FapUnit::MNS},
      {4, "lower_t_midlip", "2.2", kY, -1, FapUnit::MNS},
      {5, "raise_b_midlip", "2.3", kY, +1, FapUnit::MNS},
      {6, "stretch_l_cornerlip", "2.4", kX, +1, FapUnit::MW},
      {7, "stretch_r_cornerlip", "2.5", kX, -1, FapUnit::MW},
      {8, "lower_t_lip_lm", "2.6", kY, -1, FapUnit::MNS},
      {9, "lower_t_lip_rm", "2.7", kY, -1, FapUnit::MNS},
      {10, "raise_b_lip_lm", "2.8", kY, +1, FapUnit::MNS},
      {11, "raise_b_lip_rm", "2.9", kY, +1, FapUnit::MNS},
      {12, "raise_l_cornerlip", "2.4", kY, +1, FapUnit::MNS},
      {13, "raise_r_cornerlip", "2.5", kY, +1, FapUnit::MNS},
      {14, "thrust_jaw", "2.1", kZ, +1, FapUnit::MNS},
      {15, "shift_jaw", "2.1", kX, -1, FapUnit::MW},
      {16, "push_b_lip", "2.3", kZ, +1, FapUnit::MNS},
      {17, "push_t_lip", "2.2", kZ, +1, FapUnit::MNS},
      {18, "depress_chin", "2.10", kY, +1, FapUnit::MNS},
      {19, "close_t_l_eyelid", "3.1", kY, -1, FapUnit::IRISD},
      {20, "close_t_r_eyelid", "3.2", kY, -1, FapUnit::IRISD},
      {21, "close_b_l_eyelid", "3.3", kY, +1, FapUnit::IRISD},
      {22, "close_b_r_eyelid", "3.4", kY, +1, FapUnit::IRISD},
      {31, "raise_l_i_eyebrow", "4.1", kY, +1, FapUnit::ENS},
      {32, "raise_r_i_eyebrow", "4.2", kY, +1, FapUnit::ENS},
      {33, "raise_l_m_eyebrow", "4.3", kY, +1, FapUnit::ENS},
      {34, "raise_r_m_eyebrow", "4.4", kY, +1, FapUnit::ENS},
      {35, "raise_l_o_eyebrow", "4.5", kY, +1, FapUnit::ENS},
      {36, "raise_r_o_eyebrow", "4.6", kY, +1, FapUnit::ENS},
      {37, "squeeze_l_eyebrow", "4.1", kX, -1, FapUnit::ES},
      {38, "squeeze_r_eyebrow", "4.2", kX, +1, FapUnit::ES},
      {51, "lower_t_midlip_o", "8.1", kY, -1, FapUnit::MNS},
      {52, "raise_b_midlip_o", "8.2", kY, +1, FapUnit::MNS},
      {53, "stretch_l_cornerlip_o", "8.3", kX, +1, FapUnit::MW},
      {54, "stretch_r_cornerlip_o", "8.4", kX, -1, FapUnit::MW},
      {55, "lower_t_lip_lm_o", "8.5", kY, -1, FapUnit::MNS},
      {56, "lower_t_lip_rm_o", "8.6", kY, -1, FapUnit::MNS},
      {57, "raise_b_lip_lm_o", "8.7", kY, +1, FapUnit::MNS},
      {58, "raise_b_lip_rm_o", "8.8", kY, +1, FapUnit::MNS},
      {59, "raise_l_cornerlip_o", "8.3", kY, +1, FapUnit::MNS},
      {60, "raise_r_cornerlip_o", "8.4", kY, +1, FapUnit::MNS},
  };
  return table;
}

std::vector<int> fapValues(const Points3& face, const Points3& neutral, const Fapu& fapu) {
  std::vector<int> out;
  out.reserve(supportedFaps().size());
  for (const auto& d : supportedFaps()) {
    const double shift =
        featurePoint(face, d.featurePoint)[d.axis] - featurePoint(neutral, d.featurePoint)[d.axis];
    out.push_back(static_cast<int>(std::lround(d.sign * shift / unitOf(fapu, d.unit))));
  }
  return out;
}

double fapFrameRate(const DriveResult& k) {
  if (k.fps > 0) return k.fps;
  if (k.frames.size() >= 2) {
    const DrivenFrame &a = k.frames.front(), &b = k.frames.back();
    if (b.time > a.time) return (b.index - a.index) / (b.time - a.time);
  }
  throw DataError(
      "the frame rate is unknown: the user's track records none and the frames' "
      "times do not give one");
}

std::string serializeFap(const std::vector<DenseFrame>& dense, const Points3& neutral, double fps,
                         const std::string& name) {
  if (!(fps > 0) || !std::isfinite(fps)) throw DataError("FAP files need a positive frame rate");
  const Fapu fapu = fapuOf(neutral);
  std::string label = name.empty() ? std::string("persona") : name;
  for (char& c : label)
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r') c = '_';
  char b[256];
  std::snprintf(b, sizeof b, "2.1 %s %.6g %zu\n", label.c_str(), fps, dense.size());
  std::string out = b;
  out += std::string("# MPEG-4 FAPs written by Persona Studio ") + PERSONA_VERSION_STRING +
         " (persona export); per frame a line of 68 FAP flags, then the video frame index and "
         "the flagged FAPs' values\n";
  std::snprintf(b, sizeof b,
                "# FAPU (neutral mask, mm): ES0 %.4f ENS0 %.4f MNS0 %.4f MW0 %.4f IRISD0 %.4f "
                "(one unit = X0/1024)\n",
                fapu.es0, fapu.ens0, fapu.mns0, fapu.mw0, fapu.irisd0);
  out += b;
  out += "# FAPs:";
  for (const auto& d : supportedFaps())
    out += " " + std::to_string(d.number) + " " + std::string(d.name);
  out += "\n";
  std::string flags;
  std::vector<bool> on(kFapCount + 1, false);
  for (const auto& d : supportedFaps()) on[static_cast<std::size_t>(d.number)] = true;
  for (int n = 1; n <= kFapCount; ++n) flags += std::string(n > 1 ? " " : "") + (on[n] ? "1" : "0");
  flags += "\n";
  for (const auto& f : dense) {
    out += flags;
    out += std::to_string(f.index);
    for (int v : fapValues(f.face, neutral, fapu)) out += " " + std::to_string(v);
    out += "\n";
  }
  return out;
}

}  // namespace persona
