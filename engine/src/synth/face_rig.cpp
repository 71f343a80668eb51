#include "face_rig.h"

#include <algorithm>
#include <cmath>

namespace persona::synth {

namespace {
constexpr double kPi = 3.14159265358979323846;

double gauss(double x, double y, double cx, double cy, double sx, double sy) {
  const double dx = (x - cx) / sx, dy = (y - cy) / sy;
  return std::exp(-0.5 * (dx * dx + dy * dy));
}
double smoothstep(double e0, double e1, double v) {
  const double t = std::clamp((v - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}
double clampNormal(Rng& rng, double mean, double sd, double lo, double hi) {
  return std::clamp(normal(rng, mean, sd), lo, hi);
}

bool insidePolygon(const Points2& poly, double x, double y) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const auto& a = poly[i];
    const auto& b = poly[j];
    if ((a.y() > y) != (b.y() > y) && x < (b.x() - a.x()) * (y - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
}
double distanceToPolyline(const Points2& pts, int first, int last, double x, double y) {
  double best = 1e9;
  const Eigen::Vector2d p(x, y);
  for (int i = first; i < last; ++i) {
    const Eigen::Vector2d a = pts[i], b = pts[i + 1];
    const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + t * (b - a) - p).norm());
  }
  return best;
}
}  // namespace

int facsNumber(AU a) {
  static constexpr int numbers[kAUCount] = {1,  2,  4,  5,  6,  7,  9,  10, 12, 14, 15, 16, 17,
                                            18, 20, 22, 23, 24, 25, 26, 27, 28, 34, 43, 44};
  return numbers[static_cast<int>(a)];
}

std::optional<AU> auFromFacs(int number) {
  for (int a = 0; a < kAUCount; ++a)
    if (facsNumber(static_cast<AU>(a)) == number) return static_cast<AU>(a);
  return std::nullopt;
}

Identity sampleIdentity(Rng& rng) {
  Identity id;
  id.scale = clampNormal(rng, 1.0, 0.04, 0.9, 1.1);
  id.depth = clampNormal(rng, 70.0, 4.0, 60.0, 80.0);
  id.eyeSpacing = clampNormal(rng, 1.0, 0.04, 0.9, 1.1);
  id.eyeHeight = clampNormal(rng, 0.0, 1.5, -4.0, 4.0);
  id.eyeSize = clampNormal(rng, 1.0, 0.06, 0.85, 1.15);
  id.eyeOpen = clampNormal(rng, 1.0, 0.1, 0.75, 1.25);
  id.browRaise = clampNormal(rng, 0.0, 1.5, -4.0, 4.0);
  id.browArch = clampNormal(rng, 1.0, 0.2, 0.5, 1.5);
  id.browMobility = clampNormal(rng, 1.0, 0.15, 0.7, 1.3);
  id.noseLength = clampNormal(rng, 0.0, 2.0, -5.0, 5.0);
  id.noseWidth = clampNormal(rng, 1.0, 0.08, 0.8, 1.2);
  id.noseProtrusion = clampNormal(rng, 20.0, 2.0, 15.0, 25.0);
  id.mouthHeight = clampNormal(rng, 0.0, 2.0, -5.0, 5.0);
  id.mouthWidth = clampNormal(rng, 1.0, 0.07, 0.85, 1.15);
  id.upperLip = clampNormal(rng, 1.0, 0.15, 0.65, 1.4);
  id.lowerLip = clampNormal(rng, 1.0, 0.15, 0.65, 1.4);
  id.jawWidth = clampNormal(rng, 1.0, 0.05, 0.88, 1.12);
  id.chinHeight = clampNormal(rng, 0.0, 2.5, -6.0, 6.0);
  const double tone = uniform(rng, 0.35, 1.0);
  id.skin = Eigen::Vector3d(0.45 + 0.45 * tone, 0.3 + 0.38 * tone, 0.22 + 0.34 * tone);
  id.lips = Eigen::Vector3d(id.skin.x() * 0.92, id.skin.y() * 0.58, id.skin.z() * 0.62);
  const double hair = uniform(rng, 0.05, 0.45);
  id.brows = Eigen::Vector3d(hair, hair * 0.75, hair * 0.55);
  const double eye = uniform(rng, 0.1, 0.5);
  id.iris = Eigen::Vector3d(eye * 0.9, eye * 0.8 + 0.05, eye * 0.6 + 0.1);
  for (int a = 0; a < kAUCount; ++a) {
    id.style[a] = Eigen::Vector3d(clampNormal(rng, 1.0, 0.18, 0.6, 1.4),
                                  clampNormal(rng, 1.0, 0.18, 0.6, 1.4),
                                  clampNormal(rng, 1.0, 0.18, 0.6, 1.4));
    id.strength[a] = clampNormal(rng, 1.0, 0.15, 0.65, 1.35);
  }
  id.asymmetry = clampNormal(rng, 0.0, 0.08, -0.2, 0.2);
  return id;
}

FaceRig::FaceRig(const Identity& id) : id_(id) {
  const double s = id.scale;
  ibug_ = ibug::meanFace();
  // Eyes: spacing, height, size, opening.
  for (int side = 0; side < 2; ++side) {
    const int first = side == 0 ? 36 : 42;
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (int i = first; i < first + 6; ++i) c += ibug_[i];
    c /= 6.0;
    const Eigen::Vector2d nc(c.x() * id.eyeSpacing, c.y() + id.eyeHeight);
    for (int i = first; i < first + 6; ++i) {
      Eigen::Vector2d d = (ibug_[i] - c) * id.eyeSize;
      d.y() *= id.eyeOpen;
      ibug_[i] = nc + d;
    }
  }
  // Brows follow the eyes, plus their own height and arch.
  for (int side = 0; side < 2; ++side) {
    const int first = side == 0 ? 17 : 22;
    const Eigen::Vector2d a = ibug_[first], b = ibug_[first + 4];
    for (int i = first; i < first + 5; ++i) {
      const double t = (i - first) / 4.0;
      const double lineY = a.y() + (b.y() - a.y()) * t;
      Eigen::Vector2d p = ibug_[i];
      p.y() = lineY + (p.y() - lineY) * id.browArch + id.eyeHeight + id.browRaise;
      p.x() *= id.eyeSpacing;
      ibug_[i] = p;
    }
  }
  ibug_[27].y() += id.eyeHeight;
  for (int i = 28; i <= 30; ++i) ibug_[i].y() += id.noseLength * (i - 27) / 3.0;
  for (int i = 31; i <= 35; ++i) {
    ibug_[i].y() += id.noseLength;
    ibug_[i].x() *= id.noseWidth;
  }
  for (int i = 48; i <= 67; ++i) {
    ibug_[i].x() *= id.mouthWidth;
    ibug_[i].y() += id.mouthHeight;
  }
  const double seam = -38.0 + id.mouthHeight;
  for (int i = 49; i <= 53; ++i) ibug_[i].y() = seam + (ibug_[i].y() - seam) * id.upperLip;
  for (int i = 55; i <= 59; ++i) ibug_[i].y() = seam + (ibug_[i].y() - seam) * id.lowerLip;
  for (int i = 0; i <= 16; ++i) {
    ibug_[i].x() *= id.jawWidth;
    const double w = std::exp(-0.5 * std::pow((i - 8) / 2.5, 2));
    ibug_[i].y() += id.chinHeight * w;
  }
  for (auto& p : ibug_) p *= s;

  // The 22 hand landmarks ("left" = image left = subject's right).
  bosphorus_.resize(22);
  const auto& L = ibug_;
  bosphorus_[0] = L[17];
  bosphorus_[1] = L[19];
  bosphorus_[2] = L[21];
  bosphorus_[3] = L[22];
  bosphorus_[4] = L[24];
  bosphorus_[5] = L[26];
  bosphorus_[6] = L[36];
  bosphorus_[7] = L[39];
  bosphorus_[8] = L[42];
  bosphorus_[9] = L[45];
  const double saddleY = 0.5 * (L[27].y() + L[28].y());
  bosphorus_[10] = Eigen::Vector2d(-8.0 * s, saddleY);
  bosphorus_[11] = Eigen::Vector2d(8.0 * s, saddleY);
  bosphorus_[12] = L[31] + Eigen::Vector2d(-1.5 * s, 1.5 * s);
  bosphorus_[13] = L[30];
  bosphorus_[14] = L[35] + Eigen::Vector2d(1.5 * s, 1.5 * s);
  bosphorus_[15] = L[48];
  bosphorus_[16] = L[51];
  bosphorus_[17] = L[54];
  bosphorus_[18] = L[62];
  bosphorus_[19] = L[66];
  bosphorus_[20] = L[57];
  bosphorus_[21] = Eigen::Vector2d(0.0, L[8].y() + 0.35 * (L[57].y() - L[8].y()));

  for (int side = 0; side < 2; ++side) {
    const int inner = side == 0 ? 39 : 42, outer = side == 0 ? 36 : 45;
    const int upA = side == 0 ? 38 : 43, upB = side == 0 ? 37 : 44;
    const int loA = side == 0 ? 40 : 47, loB = side == 0 ? 41 : 46;
    Eye& e = eyes_[side];
    e.xi = L[inner].x();
    e.xo = L[outer].x();
    e.yi = L[inner].y();
    e.yo = L[outer].y();
    // Lid heights so that sin(pi t) through the lid landmarks matches on average.
    auto height = [&](int a, int b, bool upper) {
      double h = 0;
      for (int k : {a, b}) {
        const double t = e.t(L[k].x());
        const double dy = (L[k].y() - e.yMid(L[k].x())) * (upper ? 1 : -1);
        h += dy / std::max(0.2, std::sin(kPi * t));
      }
      return h / 2.0;
    };
    e.hu = height(upA, upB, true);
    e.hl = height(loA, loB, false);
    browY_[side] = 0.5 * (L[side == 0 ? 19 : 24].y() + L[side == 0 ? 20 : 23].y());
  }
  mouthY_ = 0.5 * (L[62].y() + L[66].y());
  mouthHalfWidth_ = 0.5 * (L[54].x() - L[48].x());
  upperLipTop_ = L[51].y();
  lowerLipBottom_ = L[57].y();
  noseTipY_ = L[30].y();
  noseBaseY_ = L[33].y();
  noseBridgeY_ = L[27].y();
  chinY_ = L[8].y();
  for (int i = 0; i <= 16; ++i) jaw_.push_back(L[i]);
  outerLips_.assign(ibug_.begin() + 48, ibug_.begin() + 60);
  zOffset_ = 0.0;
  zOffset_ = neutralZ(0.0, noseTipY_);
}

double FaceRig::seamY(double) const { return mouthY_; }

bool FaceRig::betweenMouthCorners(double x) const { return std::abs(x) < mouthHalfWidth_ * 0.95; }

double FaceRig::lowerFace(double x, double y) const {
  const double ax = std::abs(x);
  const double edge = 0.92 * mouthHalfWidth_;
  const double tau = ax <= edge ? 0.45 : std::min(30.0, 0.45 + (ax - edge) * 0.9);
  const double seam = seamY(x);
  return 1.0 - smoothstep(seam - tau, seam + tau, y);
}

double FaceRig::headRadius2(double x, double y) const {
  const double s = id_.scale;
  const double ax = 84.0 * s * id_.jawWidth, by = 125.0 * s, yc = 10.0 * s;
  const double rx = x / ax, ry = (y - yc) / by;
  return rx * rx + ry * ry;
}

bool FaceRig::onHead(double x, double y) const {
  const double s = id_.scale;
  if (headRadius2(x, y) >= 0.999) return false;
  if (y < -125.0 * s) return false;
  // Below the jaw only the neck remains.
  if (std::abs(x) < jaw_.back().x()) {
    // Jaw line height at x by linear interpolation along the polyline 0..16.
    for (std::size_t i = 0; i + 1 < jaw_.size(); ++i) {
      const auto& a = jaw_[i];
      const auto& b = jaw_[i + 1];
      if ((x - a.x()) * (x - b.x()) <= 0 && a.x() != b.x()) {
        const double jy = a.y() + (b.y() - a.y()) * (x - a.x()) / (b.x() - a.x());
        if (y < jy - 3.0 && std::abs(x) > 42.0 * s) return false;
        break;
      }
    }
  }
  return true;
}

double FaceRig::neutralZ(double x, double y) const {
  const double s = id_.scale;
  const double r2 = std::min(0.999, headRadius2(x, y));
  double z = id_.depth * std::pow(1.0 - std::pow(r2, 1.2), 1.0 / 2.4);
  // Nose ridge: from the bridge to the tip, then down steeply to the base.
  const double P = id_.noseProtrusion * s;
  double A = 0, sigma = 4.0 * s;
  if (y >= noseBridgeY_) {
    A = 2.0 * std::exp(-0.5 * std::pow((y - noseBridgeY_) / (6.0 * s), 2));
    sigma = 3.5 * s;
  } else if (y >= noseTipY_) {
    const double u = (noseBridgeY_ - y) / (noseBridgeY_ - noseTipY_);
    A = 2.0 + (P - 2.0) * std::pow(u, 1.6);
    sigma = (3.5 + 5.0 * u) * s;
  } else if (y >= noseBaseY_ - 1.0 * s) {
    const double v = std::min(1.0, (noseTipY_ - y) / (noseTipY_ - noseBaseY_ + 1.0 * s));
    A = P * std::pow(std::cos(v * kPi / 2.0), 0.7);
    sigma = (8.5 - 2.0 * v) * s;
  }
  z += A * std::exp(-0.5 * x * x / (sigma * sigma));
  const double alaX = 0.5 * (ibug_[35].x() - ibug_[31].x()) * 0.95, alaY = noseBaseY_ + 3.0 * s;
  z += 5.5 * s *
       std::exp(-0.5 * (std::pow((std::abs(x) - alaX) / (4.5 * s), 2) +
                        std::pow((y - alaY) / (4.5 * s), 2)));
  // Eye sockets and eyeballs.
  for (const Eye& e : eyes_) {
    const double cx = 0.5 * (e.xi + e.xo), cy = 0.5 * (e.yi + e.yo);
    z -= 7.0 * s * gauss(x, y, cx, cy, 13.0 * s, 9.0 * s);
    z += 3.0 * s * gauss(x, y, cx, cy, 6.0 * s, 6.0 * s);
  }
  // Brow ridges, cheekbones.
  for (int side = 0; side < 2; ++side) {
    const double sgn = side == 0 ? -1.0 : 1.0;
    z += 3.5 * s * gauss(x, y, sgn * 30.0 * s, browY_[side] - 3.0 * s, 22.0 * s, 5.0 * s);
    z += 5.0 * s * gauss(x, y, sgn * 42.0 * s, noseTipY_ + 8.0 * s, 13.0 * s, 12.0 * s);
  }
  // Mouth: muzzle, lips, seam groove; chin and the fold above it.
  const double mw = mouthHalfWidth_;
  z += 6.0 * s * gauss(x, y, 0.0, mouthY_, 28.0 * s, 20.0 * s);
  z += 4.5 * s * id_.upperLip * gauss(x, y, 0.0, mouthY_ + 4.5 * s, 0.75 * mw, 4.0 * s);
  z += 5.0 * s * id_.lowerLip * gauss(x, y, 0.0, mouthY_ - 5.5 * s, 0.7 * mw, 4.5 * s);
  if (std::abs(x) < mw) z -= 1.2 * std::exp(-0.5 * std::pow((y - mouthY_) / 0.8, 2));
  z += 7.0 * s * gauss(x, y, 0.0, chinY_ + 10.0 * s, 14.0 * s, 9.0 * s);
  z -= 2.0 * s * gauss(x, y, 0.0, mouthY_ - 15.0 * s, 12.0 * s, 3.0 * s);
  // Under the jaw: the neck steps back.
  for (std::size_t i = 0; i + 1 < jaw_.size(); ++i) {
    const auto& a = jaw_[i];
    const auto& b = jaw_[i + 1];
    if ((x - a.x()) * (x - b.x()) <= 0 && a.x() != b.x()) {
      const double jy = a.y() + (b.y() - a.y()) * (x - a.x()) / (b.x() - a.x());
      if (jy < noseBaseY_) z -= 32.0 * s * smoothstep(0.0, 6.0 * s, jy - y);
      break;
    }
  }
  return z - zOffset_;
}

double FaceRig::browWeight(int side, double x, double y, double innerness) const {
  const double s = id_.scale;
  const double sgn = side == 0 ? -1.0 : 1.0;
  if (sgn * x < -3.0 * s) return 0.0;
  // Height of the brow at x, along its landmarks (clamped at the ends).
  const int first = side == 0 ? 17 : 22;
  double by = browY_[side];
  const Point2& inner = ibug_[side == 0 ? 21 : 22];
  const Point2& outer = ibug_[side == 0 ? 17 : 26];
  if (sgn * x <= sgn * inner.x())
    by = inner.y();
  else if (sgn * x >= sgn * outer.x())
    by = outer.y();
  else
    for (int i = first; i < first + 4; ++i) {
      const Point2 &a = ibug_[i], &b = ibug_[i + 1];
      if ((x - a.x()) * (x - b.x()) <= 0 && a.x() != b.x()) {
        by = a.y() + (b.y() - a.y()) * (x - a.x()) / (b.x() - a.x());
        break;
      }
    }
  const double t = (std::abs(x) - 11.0 * s) / (47.0 * s);
  const double lateral = std::exp(-0.5 * std::pow((t - (1.0 - innerness)) / 0.4, 2));
  const double vertical = y >= by ? std::exp(-0.5 * std::pow((y - by) / (16.0 * s), 2))
                                  : std::exp(-0.5 * std::pow((by - y) / (5.5 * s), 2));
  return lateral * vertical * smoothstep(-3.0 * s, 3.0 * s, sgn * x);
}

bool FaceRig::inEye(double x, double y) const {
  for (const Eye& e : eyes_) {
    const double t = e.t(x);
    if (t <= 0.0 || t >= 1.0) continue;
    const double ym = e.yMid(x), sn = std::sin(kPi * t);
    if (y < ym + e.hu * sn && y > ym - e.hl * sn) return true;
  }
  return false;
}

double FaceRig::eyeLid(const Eye& e, double x, double y, double up, double low) const {
  const double t = e.t(x);
  if (t <= 0.0 || t >= 1.0) return 0.0;
  const double sn = std::sin(kPi * t);
  const double ym = e.yMid(x);
  const double yu = ym + e.hu * sn, yl = ym - e.hl * sn;
  const double yc = yl + 0.15 * (yu - yl);
  double dy = 0.0;
  if (up != 0.0 && yu - yc > 0.05) {
    const double delta = up * (yu - yc);
    double g = 0.0;
    if (y >= yc && y < yu)
      g = (y - yc) / (yu - yc);
    else if (y >= yu)
      g = 1.0 - smoothstep(yu + 3.0, yu + 12.0, y);
    dy -= delta * g;
  }
  if (low != 0.0 && yc - yl > 0.05) {
    const double delta = low * 0.45 * (yu - yl);
    double g = 0.0;
    if (y <= yc && y > yl)
      g = (yc - y) / (yc - yl);
    else if (y <= yl)
      g = smoothstep(yl - 8.0, yl - 1.0, y);
    dy += delta * g;
  }
  return dy;
}

// field()'s terms shared between AUs at one point; the shapes are evaluated only by the AUs
// that use them (this is the generator's hot path).
struct FaceRig::FieldPoint {
  FieldPoint(const FaceRig& r, AU a, int side_, double x_, double y_)
      : rig(r),
        side(side_),
        x(x_),
        y(y_),
        s(r.id_.scale),
        sgn(side_ == 0 ? -1.0 : 1.0),
        st(r.id_.style[static_cast<int>(a)]),
        mob(r.id_.browMobility),
        mw(r.mouthHalfWidth_),
        my(r.mouthY_),
        // Left and right halves blend over a wide band so asymmetric intensities leave no
        // crease.
        sideW(side_ == 1 ? smoothstep(-25.0, 25.0, x_) : 1.0 - smoothstep(-25.0, 25.0, x_)),
        eye(r.eyes_[side_]) {}
  const FaceRig& rig;
  int side;
  double x, y, s, sgn;
  const Eigen::Vector3d& st;
  double mob, mw, my, sideW;
  const Eye& eye;
  double lower() const { return rig.lowerFace(x, y); }
  double corner() const { return gauss(x, y, sgn * mw, my, 10.0 * s, 9.0 * s); }
  double cornerBroad() const { return gauss(x, y, sgn * mw, my, 13.0 * s, 11.0 * s); }
  double lips() const { return gauss(x, y, 0.0, my, mw * 0.95, 9.0 * s); }
  double lipsTight() const { return gauss(x, y, 0.0, my, mw * 0.9, 7.0 * s); }
  double jawSpan() const { return 1.0 - smoothstep(mw + 15.0 * s, 75.0 * s, std::abs(x)); }
};

// Brows, lids, cheeks and nose: AU1, 2, 4, 5, 6, 7, 9, 43, 44.
Eigen::Vector3d FaceRig::upperFaceField(AU a, const FieldPoint& f) const {
  const double x = f.x;
  const double y = f.y;
  const double s = f.s;
  const double sgn = f.sgn;
  const double sideW = f.sideW;
  const double mob = f.mob;
  const int side = f.side;
  const Eigen::Vector3d& st = f.st;
  const Eye& eye = f.eye;
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  switch (a) {
    case AU::AU1: {
      const double w = browWeight(side, x, y, 1.0);
      d = Eigen::Vector3d(-0.8 * sgn * st.y(), 5.5 * mob * st.x(), 0.0) * w;
      break;
    }
    case AU::AU2: {
      const double w = browWeight(side, x, y, 0.0);
      d = Eigen::Vector3d(0.6 * sgn * st.y(), 5.0 * mob * st.x(), 0.0) * w;
      break;
    }
    case AU::AU4: {
      const double w = browWeight(side, x, y, 0.7);
      d = Eigen::Vector3d(-3.0 * sgn * st.y(), -4.0 * mob * st.x(), 1.0 * st.z()) * w;
      d.y() += 0.6 * eyeLid(eye, x, y, 0.15, 0.0) * sideW;
      break;
    }
    case AU::AU5:
      d.y() = eyeLid(eye, x, y, -0.55 * st.x(), 0.0) + 0.8 * browWeight(side, x, y, 0.5);
      break;
    case AU::AU6: {
      const double w = gauss(x, y, sgn * 40.0 * s, noseTipY_ + 2.0 * s, 14.0 * s, 12.0 * s);
      d = Eigen::Vector3d(0.0, 3.0 * st.x() * w, 1.5 * w);
      d.y() += eyeLid(eye, x, y, 0.05, 0.5 * st.y());
      break;
    }
    case AU::AU7:
      d.y() = eyeLid(eye, x, y, 0.2 * st.x(), 0.6 * st.y());
      break;
    case AU::AU9: {
      const double w = gauss(x, y, sgn * 12.0 * s, noseBaseY_ + 6.0 * s, 8.0 * s, 9.0 * s);
      d.y() = 3.5 * st.x() * w + 3.0 * st.y() * (1.0 - f.lower()) * f.lips() * sideW -
              2.0 * browWeight(side, x, y, 1.0) + eyeLid(eye, x, y, 0.05, 0.2);
      d.z() = -1.0 * w;
      break;
    }
    case AU::AU43:
      d.y() = eyeLid(eye, x, y, 1.0, 0.1) - 0.8 * browWeight(side, x, y, 0.5);
      d.z() = 0.8 * (inEye(x, y) ? 1.0 : 0.0) * sideW;
      break;
    case AU::AU44:
      d.y() = eyeLid(eye, x, y, 0.35 * st.x(), 0.35 * st.y());
      break;
    default:
      break;
  }
  return d;
}

// Lips and mouth corners: AU10, 12, 14, 15, 16, 18, 20, 22, 23, 24, 28, 34.
Eigen::Vector3d FaceRig::mouthField(AU a, const FieldPoint& f) const {
  const double x = f.x;
  const double y = f.y;
  const double s = f.s;
  const double sgn = f.sgn;
  const double mw = f.mw;
  const double my = f.my;
  const double sideW = f.sideW;
  const Eigen::Vector3d& st = f.st;
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  switch (a) {
    case AU::AU10: {
      const double w =
          (1.0 - f.lower()) * gauss(x, y, sgn * 8.0 * s, my + 4.0 * s, 12.0 * s, 7.0 * s);
      d = Eigen::Vector3d(0.3 * sgn * w, 4.0 * st.x() * w + 1.0 * f.corner() * st.y(), 1.0 * w);
      break;
    }
    case AU::AU12: {
      const double w = gauss(x, y, sgn * mw, my, 12.0 * s, 10.0 * s);
      const double cheek = gauss(x, y, sgn * 38.0 * s, my + 25.0 * s, 15.0 * s, 12.0 * s);
      d = Eigen::Vector3d(4.0 * st.y() * sgn * w, 6.0 * st.x() * w + 2.0 * cheek, -2.0 * w);
      break;
    }
    case AU::AU14:
      d = Eigen::Vector3d(-2.0 * sgn * st.y(), 1.0 * st.x(), -3.0 * st.z()) * f.corner();
      break;
    case AU::AU15:
      d = Eigen::Vector3d(1.0 * sgn * st.y(), -5.0 * st.x(), -0.5) * f.corner();
      break;
    case AU::AU16: {
      const double w = f.lower() * gauss(x, y, sgn * 6.0 * s, my - 6.0 * s, 10.0 * s, 8.0 * s);
      d = Eigen::Vector3d(0.8 * sgn * st.y() * w, -5.0 * st.x() * w, 1.5 * w);
      break;
    }
    case AU::AU18: {
      const double w = gauss(x, y, 0.0, my, mw * 1.2, 11.0 * s);
      d = Eigen::Vector3d(-0.38 * st.x() * x * w, 0.0,
                          8.0 * st.z() * gauss(x, y, 0.0, my, mw * 0.75, 11.0 * s)) *
          sideW;
      d.y() = 0.12 * st.y() * (y - my) * w * sideW;
      break;
    }
    case AU::AU20:
      d = Eigen::Vector3d(6.0 * st.x() * sgn * f.cornerBroad(), -1.5 * f.cornerBroad(),
                          -0.5 * f.cornerBroad());
      d.y() -= 0.25 * st.y() * (y - my) * f.lips() * sideW;
      break;
    case AU::AU22:
      d = Eigen::Vector3d(-0.2 * x * f.lips(),
                          (2.5 * (1.0 - f.lower()) - 2.5 * f.lower()) * st.y() * f.lips(),
                          5.0 * st.z() * f.lips()) *
          sideW;
      break;
    case AU::AU23:
      d = Eigen::Vector3d(-1.5 * sgn * f.corner() * st.y(),
                          -0.35 * st.x() * (y - my) * f.lipsTight() * sideW,
                          -0.5 * f.lipsTight() * sideW);
      break;
    case AU::AU24:
      d = Eigen::Vector3d(-0.8 * sgn * f.corner(), -0.5 * st.x() * (y - my) * f.lipsTight() * sideW,
                          -1.5 * st.z() * f.lips() * sideW);
      break;
    case AU::AU28: {
      const double w = gauss(x, y, 0.0, my, mw * 0.85, 6.0 * s);
      const double back = gauss(x, y, 0.0, my, mw * 0.9, 10.0 * s);
      d = Eigen::Vector3d(-1.5 * sgn * f.corner(), -0.55 * st.x() * (y - my) * w * sideW,
                          -7.0 * st.z() * back * sideW);
      break;
    }
    case AU::AU34: {
      const double cheek = gauss(x, y, sgn * 42.0 * s, my + 5.0 * s, 18.0 * s, 18.0 * s);
      const double outer = gauss(x, y, sgn * 50.0 * s, my + 5.0 * s, 16.0 * s, 18.0 * s);
      d = Eigen::Vector3d(2.5 * sgn * outer + 1.0 * sgn * f.corner(),
                          -0.25 * st.y() * (y - my) * f.lipsTight() * sideW, 9.0 * st.x() * cheek);
      break;
    }
    default:
      break;
  }
  return d;
}

// Chin and jaw, and the lips parting with them: AU17, 25, 26, 27.
Eigen::Vector3d FaceRig::jawField(AU a, const FieldPoint& f) const {
  const double x = f.x;
  const double y = f.y;
  const double s = f.s;
  const double sgn = f.sgn;
  const double mw = f.mw;
  const double my = f.my;
  const double sideW = f.sideW;
  const Eigen::Vector3d& st = f.st;
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  switch (a) {
    case AU::AU17: {
      // The chin boss rises and pushes the lower lip up and forward.
      const double chin = f.lower() * gauss(x, y, 0.0, chinY_ + 12.0 * s, 16.0 * s, 12.0 * s);
      const double lowerLip = f.lower() * gauss(x, y, 0.0, my - 5.0 * s, mw * 0.8, 5.0 * s);
      d = Eigen::Vector3d(0.0, 4.5 * st.x() * chin + 3.5 * st.y() * lowerLip,
                          2.5 * f.lower() * gauss(x, y, 0.0, my - 8.0 * s, 14.0 * s, 8.0 * s)) *
          sideW;
      break;
    }
    case AU::AU25:
      d.y() = (-3.5 * st.x() * f.lower() * gauss(x, y, 0.0, my - 4.0 * s, mw * 0.9, 9.0 * s) +
               1.0 * (1.0 - f.lower()) * f.lips()) *
              sideW;
      break;
    case AU::AU26: {
      const double j = 12.0 * st.x() * f.lower() * f.jawSpan() * sideW;
      const double below = std::clamp((my - y) / 40.0, 0.0, 1.0);
      d = Eigen::Vector3d(-1.2 * sgn * f.corner(), -j * (0.85 + 0.15 * below), -0.25 * j);
      break;
    }
    case AU::AU27: {
      const double j = 24.0 * st.x() * f.lower() * f.jawSpan() * sideW;
      const double below = std::clamp((my - y) / 40.0, 0.0, 1.0);
      d = Eigen::Vector3d(-4.0 * st.y() * sgn * f.corner(),
                          -j * (0.85 + 0.15 * below) + 1.5 * (1.0 - f.lower()) * f.lips() * sideW,
                          -0.25 * j);
      break;
    }
    default:
      break;
  }
  return d;
}

// By face region; the regions' fields are in mm of a unit-scale face.
Eigen::Vector3d FaceRig::field(AU a, int side, double x, double y) const {
  const FieldPoint f(*this, a, side, x, y);
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  switch (a) {
    case AU::AU1:
    case AU::AU2:
    case AU::AU4:
    case AU::AU5:
    case AU::AU6:
    case AU::AU7:
    case AU::AU9:
    case AU::AU43:
    case AU::AU44:
      d = upperFaceField(a, f);
      break;
    case AU::AU17:
    case AU::AU25:
    case AU::AU26:
    case AU::AU27:
      d = jawField(a, f);
      break;
    case AU::AU10:
    case AU::AU12:
    case AU::AU14:
    case AU::AU15:
    case AU::AU16:
    case AU::AU18:
    case AU::AU20:
    case AU::AU22:
    case AU::AU23:
    case AU::AU24:
    case AU::AU28:
    case AU::AU34:
      d = mouthField(a, f);
      break;
    case AU::Count:
      break;
  }
  return d * f.s;
}

Eigen::Vector3d FaceRig::displacement(const Activation& act, double x, double y) const {
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  for (int a = 0; a < kAUCount; ++a)
    for (int side = 0; side < 2; ++side)
      if (act[a][side] != 0.0) d += act[a][side] * field(static_cast<AU>(a), side, x, y);
  return d;
}

Eigen::Vector3f FaceRig::albedo(double x, double y) const {
  const double s = id_.scale;
  Eigen::Vector3d c = id_.skin;
  // Cheeks a little redder, hairline above the forehead.
  const double blush = gauss(std::abs(x), y, 40.0 * s, noseTipY_ - 5.0 * s, 14.0 * s, 12.0 * s);
  c = c.cwiseProduct(Eigen::Vector3d(1.0 + 0.05 * blush, 1.0 - 0.05 * blush, 1.0 - 0.05 * blush));
  if (y > 98.0 * s) c = id_.brows * 1.1;
  // Lips inside the outer lip contour.
  if (insidePolygon(outerLips_, x, y)) c = 0.2 * c + 0.8 * id_.lips;
  // Brows: a band along each brow polyline.
  for (int first : {17, 22}) {
    const double d = distanceToPolyline(ibug_, first, first + 4, x, y - 0.5 * s);
    if (d < 2.6 * s) c = 0.15 * c + 0.85 * id_.brows;
  }
  // Eyes: sclera, iris, pupil.
  for (const Eye& e : eyes_) {
    const double t = e.t(x);
    if (t <= 0.0 || t >= 1.0) continue;
    const double ym = e.yMid(x), sn = std::sin(kPi * t);
    if (y < ym + e.hu * sn && y > ym - e.hl * sn) {
      const double cx = 0.5 * (e.xi + e.xo), cy = ym + 0.5 * (e.hu - e.hl) * 0.5;
      const double r = std::hypot(x - cx, y - cy);
      if (r < 2.2 * s)
        c = Eigen::Vector3d(0.05, 0.05, 0.06);
      else if (r < 5.4 * s)
        c = id_.iris;
      else
        c = Eigen::Vector3d(0.9, 0.88, 0.86);
    }
  }
  // Nostrils.
  for (double sgn : {-1.0, 1.0}) {
    if (gauss(x, y, sgn * 6.0 * s * id_.noseWidth, noseBaseY_ + 1.5 * s, 3.0 * s, 1.8 * s) > 0.5)
      c = Eigen::Vector3d(0.25, 0.12, 0.1);
  }
  return c.cast<float>();
}

}  // namespace persona::synth
