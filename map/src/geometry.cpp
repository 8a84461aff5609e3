#include "roadwork_map/geometry.h"

#include <cmath>
#include <cstdio>
#include <memory>

#include <ogr_geometry.h>

namespace roadwork::map {
namespace {

GeoOrigin origin_at(const LonLat& p) {
  GeoOrigin o;
  o.latitude = p.lat;
  o.longitude = p.lon;
  return o;
}

}  // namespace

std::unique_ptr<OGRPolygon> ogr_polygon(const Polyline& ring) {
  auto lr = std::make_unique<OGRLinearRing>();
  for (const auto& p : ring) lr->addPoint(p.x(), p.y());
  if (!ring.empty()) lr->addPoint(ring.front().x(), ring.front().y());
  auto poly = std::make_unique<OGRPolygon>();
  poly->addRingDirectly(lr.release());
  return poly;
}

double ogr_area(const OGRGeometry* g) {
  if (!g || g->IsEmpty()) return 0.0;
  const auto type = wkbFlatten(g->getGeometryType());
  if (type == wkbPolygon) return g->toPolygon()->get_Area();
  if (type == wkbMultiPolygon) return g->toMultiPolygon()->get_Area();
  if (type == wkbGeometryCollection) return g->toGeometryCollection()->get_Area();
  return 0.0;
}

MetricFrame::MetricFrame(const LonLat& at) : frame_(origin_at(at)) {}

Polyline MetricFrame::to_metres(const Ring& r) const {
  Polyline out;
  out.reserve(r.size());
  for (const auto& p : r) out.push_back(to_metres(p));
  return out;
}

LonLat centroid(const Ring& r) {
  LonLat mean;
  if (r.empty()) return mean;
  for (const auto& p : r) {
    mean.lon += p.lon;
    mean.lat += p.lat;
  }
  mean.lon /= static_cast<double>(r.size());
  mean.lat /= static_cast<double>(r.size());
  // The area's centroid (shoelace, in metres around the vertex mean): where the vertices are
  // uneven (a hull with many points at one end) their mean is metres off the middle.
  const MetricFrame frame(mean);
  const Polyline m = frame.to_metres(r);
  double a2 = 0, cx = 0, cy = 0;
  for (size_t i = 0; i < m.size(); ++i) {
    const Vec2& p = m[i];
    const Vec2& q = m[(i + 1) % m.size()];
    const double cross = p.x() * q.y() - q.x() * p.y();
    a2 += cross;
    cx += (p.x() + q.x()) * cross;
    cy += (p.y() + q.y()) * cross;
  }
  if (std::abs(a2) < 1e-6) return mean;  // a line or a point: the vertices' mean
  return frame.to_lonlat(Vec2(cx / (3.0 * a2), cy / (3.0 * a2)));
}

std::string ring_problem(const Ring& r) {
  if (r.size() < 3) return "outline has " + std::to_string(r.size()) + " points (a polygon needs 3)";
  for (size_t i = 0; i < r.size(); ++i)
    if (!std::isfinite(r[i].lon) || !std::isfinite(r[i].lat) || std::abs(r[i].lat) > 90.0 ||
        std::abs(r[i].lon) > 180.0)
      return "outline point " + std::to_string(i) + " is not a finite lon/lat";
  const MetricFrame frame(centroid(r));
  const auto poly = ogr_polygon(frame.to_metres(r));
  // Points on one line (or one spot) span no area; a bow-tie does, but its signed area may be 0.
  std::unique_ptr<OGRGeometry> hull(poly->ConvexHull());
  if (!hull || ogr_area(hull.get()) <= 1e-6) return "outline has no area";
  if (!poly->IsValid()) return "outline is not a simple polygon (it intersects itself)";
  return {};
}

Overlap buffered_overlap(const Ring& a, const Ring& b, double buffer_m) {
  Overlap o;
  if (a.size() < 3 || b.size() < 3) return o;
  const MetricFrame frame(centroid(a));
  const auto pa = ogr_polygon(frame.to_metres(a));
  const auto pb = ogr_polygon(frame.to_metres(b));
  std::unique_ptr<OGRGeometry> ga(pa->Buffer(buffer_m, 4));
  std::unique_ptr<OGRGeometry> gb(pb->Buffer(buffer_m, 4));
  if (!ga || !gb) return o;
  if (!ga->Intersects(gb.get())) return o;
  std::unique_ptr<OGRGeometry> inter(ga->Intersection(gb.get()));
  const double ai = ogr_area(inter.get());
  const double aa = ogr_area(ga.get()), ab = ogr_area(gb.get());
  o.intersection_m2 = ai;
  const double uni = aa + ab - ai;
  o.iou = uni > 0 ? ai / uni : 0.0;
  const double smaller = std::min(aa, ab);
  o.share_of_smaller = smaller > 0 ? ai / smaller : 0.0;
  return o;
}

double distance_to_polyline(const Vec2& p, const Polyline& line) {
  if (line.empty()) return std::numeric_limits<double>::infinity();
  if (line.size() == 1) return (p - line.front()).norm();
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i + 1 < line.size(); ++i) {
    const Vec2 a = line[i], ab = line[i + 1] - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (p - (a + t * ab)).norm());
  }
  return best;
}

double distance_m(const LonLat& a, const LonLat& b) {
  const MetricFrame f(a);
  return f.to_metres(b).norm();
}

}  // namespace roadwork::map
