#include <roadwork/geometry.h>

#include <algorithm>
#include <cmath>

#include "roadwork_sim/object_model.h"
#include "roadwork_sim/random.h"

namespace roadwork::sim {

namespace {

struct NamedKind {
  const char* name;
  ObjectKind kind;
};

// Canonical names first; aliases after.
constexpr NamedKind kKinds[] = {
    {"barrier", ObjectKind::kBarrier},
    {"traffic_cone", ObjectKind::kTrafficCone},
    {"panel_pass_left", ObjectKind::kPanelPassLeft},
    {"panel_pass_right", ObjectKind::kPanelPassRight},
    {"wall", ObjectKind::kWall},
    {"parked_car", ObjectKind::kParkedCar},
    {"pole", ObjectKind::kPole},
    {"post", ObjectKind::kPost},
    {"bin", ObjectKind::kBin},
    {"building", ObjectKind::kBuilding},
    {"tree", ObjectKind::kTree},
    {"cone", ObjectKind::kTrafficCone},
};

struct NamedColor {
  const char* name;
  Rgb rgb;
};

const NamedColor kColors[] = {
    {"white", {235, 235, 232}}, {"black", {25, 25, 28}},     {"silver", {170, 172, 175}},
    {"grey", {110, 112, 115}},  {"blue", {30, 60, 140}},     {"red", {170, 20, 20}},
    {"darkred", {110, 15, 20}}, {"green", {30, 85, 45}},     {"yellow", {230, 190, 30}},
    {"orange", {235, 95, 10}},  {"beige", {200, 185, 150}},  {"brick", {150, 70, 50}},
    {"concrete", {150, 148, 140}},
};

const Rgb kRed{200, 16, 30};
const Rgb kWhite{240, 240, 236};
const Rgb kOrange{245, 100, 15};
const Rgb kDark{30, 30, 32};

Rgb named_or(const std::string& name, Rgb fallback) {
  for (const auto& c : kColors)
    if (name == c.name) return c.rgb;
  return fallback;
}

Rgb jitter(Rgb c, Rng& rng, double amount) {
  auto f = [&](std::uint8_t v) {
    return static_cast<std::uint8_t>(std::clamp(v * (1.0 + rng.uniform(-amount, amount)), 0.0, 255.0));
  };
  return Rgb{f(c.r), f(c.g), f(c.b)};
}

std::uint8_t to_byte(double v) { return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L)); }

Rgb scaled(Rgb c, double f) { return Rgb{to_byte(c.r * f), to_byte(c.g * f), to_byte(c.b * f)}; }

Rgb blend(Rgb a, Rgb b, double f) {
  return Rgb{to_byte(a.r + (b.r - a.r) * f), to_byte(a.g + (b.g - a.g) * f), to_byte(a.b + (b.b - a.b) * f)};
}

// Hue in degrees [0, 360), saturation and value in [0, 1].
struct Hsv {
  double h = 0.0, s = 0.0, v = 0.0;
};

Hsv to_hsv(Rgb c) {
  const double r = c.r / 255.0, g = c.g / 255.0, b = c.b / 255.0;
  const double hi = std::max({r, g, b}), lo = std::min({r, g, b}), d = hi - lo;
  Hsv out;
  out.v = hi;
  out.s = hi > 0 ? d / hi : 0.0;
  if (d <= 0) return out;
  if (hi == r) out.h = 60.0 * std::fmod((g - b) / d, 6.0);
  else if (hi == g) out.h = 60.0 * ((b - r) / d + 2.0);
  else out.h = 60.0 * ((r - g) / d + 4.0);
  if (out.h < 0) out.h += 360.0;
  return out;
}

Rgb from_hsv(Hsv c) {
  const double h = std::fmod(std::fmod(c.h, 360.0) + 360.0, 360.0) / 60.0;
  const double s = std::clamp(c.s, 0.0, 1.0), v = std::clamp(c.v, 0.0, 1.0);
  const double chroma = v * s, x = chroma * (1.0 - std::abs(std::fmod(h, 2.0) - 1.0)), m = v - chroma;
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h) % 6) {
    case 0: r = chroma; g = x; break;
    case 1: r = x; g = chroma; break;
    case 2: g = chroma; b = x; break;
    case 3: g = x; b = chroma; break;
    case 4: r = x; b = chroma; break;
    default: r = chroma; b = x; break;
  }
  return Rgb{to_byte((r + m) * 255.0), to_byte((g + m) * 255.0), to_byte((b + m) * 255.0)};
}

// Brown-grey road dirt that worn sheeting fades towards.
const Rgb kDirt{98, 90, 76};

// Wear of a randomised device: every lighter face and decal is dulled towards dirt by its own
// share of the device's wear (dark feet and plates stay as they are).
void apply_wear(ObjectModel& m, const DeviceAppearance& a) {
  Rng rng(a.wear_seed);
  auto wear = [&](Rgb& c) {
    const double share = a.wear * rng.uniform(0.3, 1.0);
    if (std::max({c.r, c.g, c.b}) > 110) c = blend(c, kDirt, share);
  };
  for (auto& f : m.faces) {
    wear(f.color);
    for (auto& d : f.decals) wear(d.color);
  }
}

// Local frame of one object: x along pose.yaw, y left, z up.
class Builder {
 public:
  Builder(const Pose2& pose, ObjectModel* m) : pose_(pose), m_(m) {}

  Vec3 world(double x, double y, double z) const {
    const Vec2 p = pose_.to_world(Vec2(x, y));
    return Vec3(p.x(), p.y(), z);
  }
  Vec3 world_dir(double x, double y, double z) const {
    const double c = std::cos(pose_.yaw), s = std::sin(pose_.yaw);
    return Vec3(c * x - s * y, s * x + c * y, z);
  }

  Polyline rect(double cx, double cy, double l, double w) const {
    Polyline p;
    for (const auto& [sx, sy] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}})
      p.push_back(pose_.to_world(Vec2(cx + sx * l / 2, cy + sy * w / 2)));
    return p;  // counter-clockwise
  }

  Polyline ngon(double cx, double cy, double r, int n) const {
    Polyline p;
    for (int i = 0; i < n; ++i) {
      const double a = (i + 0.5) * 2 * M_PI / n;
      p.push_back(pose_.to_world(Vec2(cx + r * std::cos(a), cy + r * std::sin(a))));
    }
    return p;
  }

  void solid(Polyline fp, double z0, double z1) { m_->solids.push_back(Solid{std::move(fp), z0, z1}); }

  // Box faces (no bottom). Returns the index of the first face: -x, +x, -y, +y, top.
  size_t box(double cx, double cy, double l, double w, double z0, double z1, Rgb side, Rgb top, bool two_sided = false) {
    const size_t first = m_->faces.size();
    const double x0 = cx - l / 2, x1 = cx + l / 2, y0 = cy - w / 2, y1 = cy + w / 2;
    add_face({world(x0, y1, z0), world(x0, y0, z0), world(x0, y0, z1), world(x0, y1, z1)}, world_dir(-1, 0, 0), side, two_sided);
    add_face({world(x1, y0, z0), world(x1, y1, z0), world(x1, y1, z1), world(x1, y0, z1)}, world_dir(1, 0, 0), side, two_sided);
    add_face({world(x0, y0, z0), world(x1, y0, z0), world(x1, y0, z1), world(x0, y0, z1)}, world_dir(0, -1, 0), side, two_sided);
    add_face({world(x1, y1, z0), world(x0, y1, z0), world(x0, y1, z1), world(x1, y1, z1)}, world_dir(0, 1, 0), side, two_sided);
    add_face({world(x0, y0, z1), world(x1, y0, z1), world(x1, y1, z1), world(x0, y1, z1)}, Vec3(0, 0, 1), top, two_sided);
    return first;
  }

  // Frustum side faces between two rings plus an optional top.
  void frustum(double cx, double cy, double r0, double r1, double z0, double z1, int n, Rgb color, bool top) {
    for (int i = 0; i < n; ++i) {
      const double a0 = i * 2 * M_PI / n, a1 = (i + 1) * 2 * M_PI / n, am = (a0 + a1) / 2;
      auto ring = [&](double r, double a, double z) { return world(cx + r * std::cos(a), cy + r * std::sin(a), z); };
      const double slope = (r0 - r1) / std::max(1e-6, z1 - z0);
      Vec3 n3 = world_dir(std::cos(am), std::sin(am), slope).normalized();
      add_face({ring(r0, a0, z0), ring(r0, a1, z0), ring(r1, a1, z1), ring(r1, a0, z1)}, n3, color, false);
    }
    if (top && r1 > 0.005) {
      std::vector<Vec3> pts;
      for (int i = 0; i < n; ++i) {
        const double a = i * 2 * M_PI / n;
        pts.push_back(world(cx + r1 * std::cos(a), cy + r1 * std::sin(a), z1));
      }
      add_face(std::move(pts), Vec3(0, 0, 1), color, false);
    }
  }

  void add_face(std::vector<Vec3> pts, Vec3 normal, Rgb color, bool two_sided) {
    Face f;
    f.points = std::move(pts);
    f.normal = normal;
    f.color = color;
    f.two_sided = two_sided;
    m_->faces.push_back(std::move(f));
  }

  // Decal on a vertical face given in face coordinates: u along `u_dir` (local xy), v = height.
  // `origin` is the local (x, y) of u = 0 on the face plane, pushed off the face by `off` along
  // the face normal (local xy) so the decal lies in front of it.
  void decal(size_t face, const Polyline& uv, Vec2 origin, Vec2 u_dir, Vec2 normal, Rgb color, double retro = 1.0) {
    Face::Decal d;
    d.color = color;
    d.retro = retro;
    const Vec2 o = origin + normal * 0.002;
    for (const auto& q : uv) {
      const Vec2 p = o + u_dir * q.x();
      d.points.push_back(world(p.x(), p.y(), q.y()));
    }
    m_->faces[face].decals.push_back(std::move(d));
  }

 private:
  Pose2 pose_;
  ObjectModel* m_;
};

Polyline uv_rect(double u0, double v0, double u1, double v1) {
  return Polyline{Vec2(u0, v0), Vec2(u1, v0), Vec2(u1, v1), Vec2(u0, v1)};
}

// Diagonal stripes inside the rectangle [u0,u1] x [v0,v1]: bands of `band` (measured along v)
// where v + slope*u is constant; slope +1 gives stripes falling towards +u.
std::vector<Polyline> diagonal_stripes(double u0, double v0, double u1, double v1, double slope, double band) {
  std::vector<Polyline> out;
  const Polyline r = uv_rect(u0, v0, u1, v1);
  double wmin = 1e9, wmax = -1e9;
  for (const auto& p : r) {
    wmin = std::min(wmin, p.y() + slope * p.x());
    wmax = std::max(wmax, p.y() + slope * p.x());
  }
  const double big = 10.0;
  // Start so that the top corner band on the "pass" side is red, as on real boards.
  int k = 0;
  for (double c = wmax - band; c > wmin - band; c -= band, ++k) {
    if (k % 2) continue;
    // Band {c <= v + slope*u <= c + band} as a large counter-clockwise parallelogram.
    Polyline par{Vec2(-big, c + slope * big), Vec2(big, c - slope * big), Vec2(big, c + band - slope * big),
                 Vec2(-big, c + band + slope * big)};
    if (geometry::signed_area(par) < 0) std::reverse(par.begin(), par.end());
    Polyline clipped = geometry::convex_intersection(r, par);
    if (clipped.size() >= 3 && geometry::area(clipped) > 1e-6) out.push_back(clipped);
  }
  return out;
}

void finish_footprint(ObjectModel& m) {
  Polyline pts;
  double h = 0.0;
  for (const auto& s : m.solids) {
    h = std::max(h, s.z1);
    if (s.z1 <= kFootprintClearance) continue;
    pts.insert(pts.end(), s.footprint.begin(), s.footprint.end());
  }
  m.footprint = geometry::convex_hull(pts);
  m.height = h;
}

// ---------------------------------------------------------------- the models
void build_barrier(Builder& b, ObjectModel& m, const ObjectShape& shape, const DeviceAppearance* a) {
  const double l = shape.length > 0 ? shape.length : 1.8;
  const double t = 0.05;
  const double h = shape.height > 0 ? shape.height : 1.0;
  m.length = l;
  m.width = t;
  // Feet: rubber bases under both ends, too low for the LUX (labelled ground).
  for (double sx : {-1.0, 1.0}) {
    b.solid(b.rect(sx * (l / 2 - 0.08), 0, 0.12, 0.55), 0.0, 0.08);
    b.box(sx * (l / 2 - 0.08), 0, 0.12, 0.55, 0.0, 0.08, kDark, kDark);
  }
  // The element: boards and lattice in one frame; the LUX sees it as one plate.
  const double zb = 0.15 * h, z_low1 = 0.40 * h, z_top0 = 0.75 * h;
  b.solid(b.rect(0, 0, l, t), zb, h);
  // A randomised device has its own white for the boards and ends, red for the blocks, wider or
  // narrower blocks, and retroreflective boards.
  const Rgb white = a ? a->white : kWhite, red = a ? a->red : kRed;
  const Rgb board = a ? a->white : Rgb{205, 205, 200};
  const Rgb bar = a ? scaled(a->white, 215.0 / 240.0) : Rgb{215, 215, 212};
  const double retro = a ? a->retro_gain : 1.0;
  const size_t f = b.box(0, 0, l, t, zb, h, board, white);
  m.faces[f].color = white;
  m.faces[f + 1].color = white;
  // Both long faces: red/white blocks on the upper and lower board, grey lattice between.
  const double block = a ? 0.3 * a->stripe_scale : 0.3;
  const int blocks = std::max(3, static_cast<int>(std::round(l / block)) | 1);  // odd: red at both ends
  for (int side = 0; side < 2; ++side) {
    const size_t face = f + 2 + static_cast<size_t>(side);
    m.faces[face].retro = retro;
    const Vec2 normal(0, side == 0 ? -1 : 1);
    const Vec2 origin(-l / 2, normal.y() * t / 2);
    const Vec2 u(1, 0);
    b.decal(face, uv_rect(0, z_low1, l, z_top0), origin, u, normal, Rgb{150, 152, 150});
    for (int i = 0; i < 5; ++i) {  // lattice bars
      const double uc = l * (i + 1) / 6.0;
      b.decal(face, uv_rect(uc - 0.015, z_low1, uc + 0.015, z_top0), origin, u, normal, bar);
    }
    for (int i = 0; i < blocks; i += 2) {
      const double u0 = l * i / blocks, u1 = l * (i + 1) / blocks;
      b.decal(face, uv_rect(u0, z_top0, u1, h - 0.01), origin, u, normal, red, retro);
      b.decal(face, uv_rect(u0, zb + 0.01, u1, z_low1), origin, u, normal, red, retro);
    }
  }
}

void build_panel(Builder& b, ObjectModel& m, const ObjectShape& shape, bool pass_right, const DeviceAppearance* a) {
  const double w = shape.width > 0 ? shape.width : 0.30;
  const double board_top = shape.height > 0 ? shape.height : 1.30;
  const double board_bottom = std::max(0.2, board_top - 1.0);
  const double t = 0.04;
  m.length = t;
  m.width = w;
  // Foot plate (below the ground filter) and the post up to the board.
  b.solid(b.rect(0, 0, 0.70, 0.40), 0.0, 0.09);
  b.box(0, 0, 0.70, 0.40, 0.0, 0.09, kDark, Rgb{40, 40, 42});
  b.solid(b.rect(0, 0, 0.05, 0.05), 0.09, board_bottom);
  b.box(0, 0, 0.05, 0.05, 0.09, board_bottom, Rgb{60, 60, 60}, Rgb{60, 60, 60});
  b.solid(b.rect(0, 0, t, w), board_bottom, board_top);
  const Rgb white = a ? a->white : kWhite, red = a ? a->red : kRed;
  const double retro = a ? a->retro_gain : 1.0;
  const size_t f = b.box(0, 0, t, w, board_bottom, board_top, white, white);
  m.faces[f + 1].color = Rgb{150, 150, 150};  // plain back
  m.faces[f].retro = retro;                   // the sheeted front
  // Front face (normal -x, seen by approaching traffic). Face u runs to the driver's right = -y.
  const Vec2 origin(-t / 2, 0), u_dir(0, -1), normal(-1, 0);
  // Stripes falling towards the right (+u) for pass right: v + u = const.
  const double slope = pass_right ? 1.0 : -1.0;
  const double band = a ? 0.22 * a->stripe_scale : 0.22;
  for (const auto& s : diagonal_stripes(-w / 2, board_bottom, w / 2, board_top, slope, band))
    b.decal(f, s, origin, u_dir, normal, red, retro);
  if (shape.light) {
    b.solid(b.rect(0, 0, 0.10, 0.20), board_top, board_top + 0.30);
    const size_t lf = b.box(0, 0, 0.10, 0.20, board_top + 0.02, board_top + 0.30, Rgb{35, 35, 35}, Rgb{35, 35, 35});
    b.box(0, 0, 0.04, 0.04, board_top, board_top + 0.02, Rgb{35, 35, 35}, Rgb{35, 35, 35});
    Polyline lens;
    for (int i = 0; i < 10; ++i) {
      const double a = i * 2 * M_PI / 10;
      lens.push_back(Vec2(0.075 * std::cos(a), board_top + 0.16 + 0.075 * std::sin(a)));
    }
    b.decal(lf, lens, Vec2(-0.05, 0), u_dir, normal, Rgb{255, 205, 40});
  }
}

void build_cone(Builder& b, ObjectModel& m, const ObjectShape& shape, const DeviceAppearance* a) {
  const double h = shape.height > 0 ? shape.height : 0.75;
  const double s = h / 0.75;
  m.length = m.width = 0.38 * s;
  b.solid(b.rect(0, 0, 0.38 * s, 0.38 * s), 0.0, 0.04 * s);
  b.box(0, 0, 0.38 * s, 0.38 * s, 0.0, 0.04 * s, kDark, Rgb{40, 40, 40});
  const double r_bottom = 0.17 * s, r_top = 0.03 * s, z0 = 0.04 * s;
  auto radius = [&](double z) { return r_bottom + (r_top - r_bottom) * (z - z0) / (h - z0); };
  // Bands: orange, white, orange, white, orange (white sleeves are the reflective ones).
  double cuts[] = {z0, 0.33 * s, 0.45 * s, 0.53 * s, 0.62 * s, h};
  if (a)  // a randomised cone's sleeves are wider or narrower about their middles
    for (int i : {1, 3}) {
      const double mid = 0.5 * (cuts[i] + cuts[i + 1]), half = 0.5 * (cuts[i + 1] - cuts[i]) * a->stripe_scale;
      cuts[i] = mid - half;
      cuts[i + 1] = mid + half;
    }
  const Rgb white = a ? a->white : kWhite, orange = a ? a->orange : kOrange;
  for (int i = 0; i < 5; ++i) {
    const Rgb c = (i % 2) ? white : orange;
    const size_t first = m.faces.size();
    b.frustum(0, 0, radius(cuts[i]), radius(cuts[i + 1]), cuts[i], cuts[i + 1], 12, c, i == 4);
    if (a && (i % 2))
      for (size_t k = first; k < m.faces.size(); ++k) m.faces[k].retro = a->retro_gain;
  }
  // LiDAR solids: three stacked octagons following the taper.
  const double slabs[] = {z0, 0.30 * s, 0.55 * s, h};
  for (int i = 0; i < 3; ++i) b.solid(b.ngon(0, 0, radius(0.5 * (slabs[i] + slabs[i + 1])), 8), slabs[i], slabs[i + 1]);
}

void build_wall(Builder& b, ObjectModel& m, const ObjectShape& shape, Rng& rng) {
  const double l = shape.length > 0 ? shape.length : 4.0;
  const double t = shape.width > 0 ? shape.width : 0.30;
  const double h = shape.height > 0 ? shape.height : 2.2;
  m.length = l;
  m.width = t;
  const Rgb base = shape.color.empty() ? jitter(rng.chance(0.3) ? named_or("brick", {}) : named_or("concrete", {}), rng, 0.12)
                                       : named_or(shape.color, {});
  b.solid(b.rect(0, 0, l, t), 0.0, h);
  const size_t f = b.box(0, 0, l, t, 0.0, h, base, jitter(base, rng, 0.05));
  // Joints between wall elements every ~2.5 m, and a darker base strip (dirt).
  for (int side = 0; side < 2; ++side) {
    const size_t face = f + 2 + static_cast<size_t>(side);
    const Vec2 normal(0, side == 0 ? -1 : 1), origin(-l / 2, normal.y() * t / 2), u(1, 0);
    const Rgb dark{static_cast<std::uint8_t>(base.r * 0.7), static_cast<std::uint8_t>(base.g * 0.7),
                   static_cast<std::uint8_t>(base.b * 0.7)};
    b.decal(face, uv_rect(0, 0, l, 0.25), origin, u, normal, dark);
    for (double uj = 2.5; uj < l - 0.2; uj += 2.5) b.decal(face, uv_rect(uj - 0.02, 0, uj + 0.02, h), origin, u, normal, dark);
  }
}

void build_car(Builder& b, ObjectModel& m, const ObjectShape& shape, Rng& rng) {
  const double l = shape.length > 0 ? shape.length : 4.5;
  const double w = shape.width > 0 ? shape.width : 1.80;
  const double h = shape.height > 0 ? shape.height : 1.45;
  m.length = l;
  m.width = w;
  static const char* palette[] = {"white", "black", "silver", "grey", "blue", "red", "darkred", "green", "beige"};
  const Rgb paint = shape.color.empty() ? jitter(named_or(palette[rng.below(9)], {}), rng, 0.08) : named_or(shape.color, {});
  const double zb = 0.30, zw = 0.45 + 0.2 * (h - 1.45);  // body bottom, body top (belt line)
  const double body_top = std::max(zw + 0.4, h * 0.69);
  for (double sx : {-1.0, 1.0})
    for (double sy : {-1.0, 1.0}) {
      b.solid(b.rect(sx * l * 0.30, sy * (w / 2 - 0.12), 0.64, 0.22), 0.0, zb + 0.05);
      b.box(sx * l * 0.30, sy * (w / 2 - 0.12), 0.64, 0.22, 0.0, zb + 0.05, Rgb{20, 20, 20}, Rgb{20, 20, 20});
    }
  b.solid(b.rect(0, 0, l, w), zb, body_top);
  const size_t body = b.box(0, 0, l, w, zb, body_top, paint, paint);
  // Lights: rear red, front light grey, on the end faces.
  for (double sy : {-1.0, 1.0}) {
    b.decal(body, uv_rect(-sy * (w / 2 - 0.05) - 0.12, body_top - 0.25, -sy * (w / 2 - 0.05) + 0.12, body_top - 0.12),
            Vec2(-l / 2, 0), Vec2(0, -1), Vec2(-1, 0), Rgb{150, 10, 10});
    b.decal(body + 1, uv_rect(sy * (w / 2 - 0.05) - 0.12, body_top - 0.22, sy * (w / 2 - 0.05) + 0.12, body_top - 0.12),
            Vec2(l / 2, 0), Vec2(0, 1), Vec2(1, 0), Rgb{225, 225, 215});
  }
  const double cl = l * 0.52, cw = w * 0.88;
  b.solid(b.rect(-0.05 * l, 0, cl, cw), body_top, h);
  const size_t cab = b.box(-0.05 * l, 0, cl, cw, body_top, h, paint, paint);
  const Rgb glass{35, 45, 55};
  const double gz0 = body_top + 0.04, gz1 = h - 0.05;
  b.decal(cab, uv_rect(-cw / 2 + 0.08, gz0, cw / 2 - 0.08, gz1), Vec2(-0.05 * l - cl / 2, 0), Vec2(0, -1), Vec2(-1, 0), glass);
  b.decal(cab + 1, uv_rect(-cw / 2 + 0.08, gz0, cw / 2 - 0.08, gz1), Vec2(-0.05 * l + cl / 2, 0), Vec2(0, 1), Vec2(1, 0), glass);
  for (int side = 0; side < 2; ++side) {
    const Vec2 normal(0, side == 0 ? -1 : 1);
    b.decal(cab + 2 + static_cast<size_t>(side), uv_rect(0.1, gz0, cl - 0.1, gz1), Vec2(-0.05 * l - cl / 2, normal.y() * cw / 2),
            Vec2(1, 0), normal, glass);
  }
}

void build_pole(Builder& b, ObjectModel& m, const ObjectShape& shape) {
  const double h = shape.height > 0 ? shape.height : 4.5;
  const double r = shape.width > 0 ? shape.width / 2 : 0.06;
  m.length = m.width = 2 * r;
  b.solid(b.ngon(0, 0, r, 8), 0.0, h);
  b.frustum(0, 0, r, r, 0.0, h, 8, Rgb{120, 122, 125}, true);
  // A traffic sign near the top, facing approaching traffic.
  const size_t sign = b.box(-r - 0.02, 0, 0.02, 0.6, h - 0.9, h - 0.3, Rgb{30, 70, 160}, Rgb{180, 180, 180});
  b.decal(sign, uv_rect(-0.2, h - 0.8, 0.2, h - 0.4), Vec2(-r - 0.03, 0), Vec2(0, -1), Vec2(-1, 0), Rgb{235, 235, 235});
}

void build_post(Builder& b, ObjectModel& m, const ObjectShape& shape) {
  const double h = shape.height > 0 ? shape.height : 1.0;
  const double w = shape.width > 0 ? shape.width : 0.12;
  m.length = m.width = w;
  b.solid(b.rect(0, 0, w, w), 0.0, h);
  const size_t f = b.box(0, 0, w, w, 0.0, h, kWhite, kRed);
  // Horizontal red bands all round: a bollard, not a roadwork object.
  const int bands = 5;
  for (int side = 0; side < 4; ++side) {
    Vec2 normal, u, origin;
    if (side == 0) { normal = Vec2(-1, 0); u = Vec2(0, -1); origin = Vec2(-w / 2, w / 2); }
    if (side == 1) { normal = Vec2(1, 0); u = Vec2(0, 1); origin = Vec2(w / 2, -w / 2); }
    if (side == 2) { normal = Vec2(0, -1); u = Vec2(1, 0); origin = Vec2(-w / 2, -w / 2); }
    if (side == 3) { normal = Vec2(0, 1); u = Vec2(-1, 0); origin = Vec2(w / 2, w / 2); }
    for (int i = 0; i < bands; i += 2)
      b.decal(f + static_cast<size_t>(side), uv_rect(0, h * i / bands, w, h * (i + 1) / bands), origin, u, normal, kRed);
  }
}

void build_bin(Builder& b, ObjectModel& m, const ObjectShape& shape) {
  const double l = shape.length > 0 ? shape.length : 0.55;
  const double w = shape.width > 0 ? shape.width : 0.60;
  const double h = shape.height > 0 ? shape.height : 1.0;
  m.length = l;
  m.width = w;
  const Rgb c = shape.color.empty() ? Rgb{240, 110, 10} : named_or(shape.color, {});
  b.solid(b.rect(0, 0, l, w), 0.0, h);
  b.box(0, 0, l, w, 0.05, h - 0.06, c, c);
  b.box(0, 0, l + 0.04, w + 0.04, h - 0.06, h, Rgb{200, 85, 10}, Rgb{205, 90, 12});
  b.box(0, 0, l * 0.9, w * 0.9, 0.0, 0.05, kDark, kDark);
}

void build_building(Builder& b, ObjectModel& m, const ObjectShape& shape, Rng& rng) {
  const double l = shape.length > 0 ? shape.length : 16.0;
  const double w = shape.width > 0 ? shape.width : 12.0;
  const double h = shape.height > 0 ? shape.height : 12.0;
  m.length = l;
  m.width = w;
  static const Rgb facades[] = {{215, 200, 170}, {190, 180, 165}, {170, 110, 85}, {225, 220, 205},
                                {160, 165, 170}, {205, 170, 120}, {120, 125, 130}};
  const Rgb f = shape.color.empty() ? jitter(facades[rng.below(7)], rng, 0.07) : named_or(shape.color, {});
  b.solid(b.rect(0, 0, l, w), 0.0, h);
  const size_t face = b.box(0, 0, l, w, 0.0, h, f, Rgb{90, 80, 75});
  const Rgb glass = jitter(Rgb{55, 65, 80}, rng, 0.2);
  const int floors = std::max(1, static_cast<int>(h / 3.0));
  for (int side = 0; side < 2; ++side) {  // the long faces carry windows
    const Vec2 normal(0, side == 0 ? -1 : 1), origin(-l / 2, normal.y() * w / 2), u(1, 0);
    const int cols = std::clamp(static_cast<int>(l / 3.0), 1, 8);
    for (int fl = 0; fl < std::min(floors, 6); ++fl)
      for (int c = 0; c < cols; ++c) {
        const double uc = l * (c + 0.5) / cols, vc = 1.6 + fl * 3.0;
        if (vc + 0.8 > h) continue;
        b.decal(face + 2 + static_cast<size_t>(side), uv_rect(uc - 0.6, vc - 0.7, uc + 0.6, vc + 0.7), origin, u, normal, glass);
      }
  }
}

void build_tree(Builder& b, ObjectModel& m, const ObjectShape& shape, Rng& rng) {
  const double h = shape.height > 0 ? shape.height : 7.0;
  const double r = shape.width > 0 ? shape.width / 2 : 2.0;
  m.length = m.width = 2 * r;
  b.solid(b.ngon(0, 0, 0.15, 8), 0.0, h * 0.4);
  b.frustum(0, 0, 0.16, 0.12, 0.0, h * 0.4, 8, Rgb{85, 60, 40}, false);
  const Rgb leaf = jitter(Rgb{50, 95, 40}, rng, 0.2);
  b.solid(b.ngon(0, 0, r, 8), h * 0.35, h);
  b.frustum(0, 0, r * 0.8, r, h * 0.35, h * 0.6, 8, leaf, false);
  b.frustum(0, 0, r, r * 0.45, h * 0.6, h, 8, jitter(leaf, rng, 0.1), true);
}

}  // namespace

ObjectKind object_kind_from_name(const std::string& name) {
  for (const auto& k : kKinds)
    if (name == k.name) return k.kind;
  return ObjectKind::kUnknown;
}

const char* object_kind_name(ObjectKind k) {
  for (const auto& e : kKinds)
    if (e.kind == k) return e.name;
  return "unknown";
}

std::vector<std::string> object_kind_names() {
  std::vector<std::string> out;
  for (const auto& k : kKinds)
    if (std::string(k.name) != "cone") out.push_back(k.name);
  return out;
}

std::vector<std::string> color_names() {
  std::vector<std::string> out;
  for (const auto& c : kColors) out.push_back(c.name);
  return out;
}

int object_class_id(ObjectKind k) {
  switch (k) {
    case ObjectKind::kBarrier: return kBarrier;
    case ObjectKind::kTrafficCone: return kTrafficCone;
    case ObjectKind::kPanelPassLeft: return kPanelPassLeft;
    case ObjectKind::kPanelPassRight: return kPanelPassRight;
    default: return -1;
  }
}

bool is_panel_kind(ObjectKind k) { return k == ObjectKind::kPanelPassLeft || k == ObjectKind::kPanelPassRight; }
bool is_roadwork_kind(ObjectKind k) { return object_class_id(k) >= 0; }
bool is_scenery_kind(ObjectKind k) { return k == ObjectKind::kBuilding || k == ObjectKind::kTree; }

double default_length(ObjectKind kind) {
  switch (kind) {
    case ObjectKind::kBarrier: return 1.8;
    case ObjectKind::kTrafficCone: return 0.38;
    case ObjectKind::kPanelPassLeft:
    case ObjectKind::kPanelPassRight: return 0.70;  // foot plate
    case ObjectKind::kWall: return 4.0;
    case ObjectKind::kParkedCar: return 4.5;
    case ObjectKind::kPole: return 0.12;
    case ObjectKind::kPost: return 0.12;
    case ObjectKind::kBin: return 0.55;
    case ObjectKind::kBuilding: return 16.0;
    case ObjectKind::kTree: return 4.0;
    default: return 1.0;
  }
}

double default_width(ObjectKind kind) {
  switch (kind) {
    case ObjectKind::kBarrier: return 0.55;  // feet
    case ObjectKind::kTrafficCone: return 0.38;
    case ObjectKind::kPanelPassLeft:
    case ObjectKind::kPanelPassRight: return 0.40;
    case ObjectKind::kWall: return 0.30;
    case ObjectKind::kParkedCar: return 1.80;
    case ObjectKind::kPole: return 0.12;
    case ObjectKind::kPost: return 0.12;
    case ObjectKind::kBin: return 0.60;
    case ObjectKind::kBuilding: return 12.0;
    case ObjectKind::kTree: return 4.0;
    default: return 1.0;
  }
}

DeviceAppearance draw_device_appearance(std::uint64_t seed) {
  Rng rng(seed, Stream::kRandomise, 1);
  DeviceAppearance a;
  // Traffic red: hue within +-8 degrees of RAL 3020 (more turns it orange or crimson), value
  // +-8 %, slightly less saturated when faded.
  Hsv red = to_hsv(kRed);
  red.h += rng.uniform(-8.0, 8.0);
  red.v *= rng.uniform(0.92, 1.08);
  red.s *= rng.uniform(0.90, 1.0);
  a.red = from_hsv(red);
  // White: off-white to light grey, with a slight warm or cool cast.
  const double level = rng.uniform(200.0, 245.0), cast = rng.uniform(-3.0, 3.0);
  a.white = Rgb{to_byte(level + cast), to_byte(level), to_byte(level - cast)};
  // Cone orange: hue +-6 degrees about the stock orange, saturation 70-100 %.
  Hsv orange = to_hsv(kOrange);
  orange.h += rng.uniform(-6.0, 6.0);
  orange.s = rng.uniform(0.70, 1.0);
  orange.v *= rng.uniform(0.92, 1.0);
  a.orange = from_hsv(orange);
  a.stripe_scale = rng.uniform(0.8, 1.2);
  a.wear = rng.uniform(0.0, 0.35);
  a.retro_gain = rng.uniform(1.0, 1.3);
  a.wear_seed = rng.next();
  return a;
}

ObjectModel build_object_model(ObjectKind kind, const Pose2& pose, const ObjectShape& shape, std::uint64_t variant,
                               const DeviceAppearance* appearance) {
  ObjectModel m;
  Builder b(pose, &m);
  Rng rng(variant, Stream::kAppearance);
  const DeviceAppearance* a = is_roadwork_kind(kind) ? appearance : nullptr;
  switch (kind) {
    case ObjectKind::kBarrier: build_barrier(b, m, shape, a); break;
    case ObjectKind::kTrafficCone: build_cone(b, m, shape, a); break;
    case ObjectKind::kPanelPassLeft: build_panel(b, m, shape, false, a); break;
    case ObjectKind::kPanelPassRight: build_panel(b, m, shape, true, a); break;
    case ObjectKind::kWall: build_wall(b, m, shape, rng); break;
    case ObjectKind::kParkedCar: build_car(b, m, shape, rng); break;
    case ObjectKind::kPole: build_pole(b, m, shape); break;
    case ObjectKind::kPost: build_post(b, m, shape); break;
    case ObjectKind::kBin: build_bin(b, m, shape); break;
    case ObjectKind::kBuilding: build_building(b, m, shape, rng); break;
    case ObjectKind::kTree: build_tree(b, m, shape, rng); break;
    default: break;
  }
  if (a) apply_wear(m, *a);
  finish_footprint(m);
  return m;
}

}  // namespace roadwork::sim
