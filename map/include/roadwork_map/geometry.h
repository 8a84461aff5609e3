// Metric geometry on lon/lat rings (GEOS through GDAL/OGR).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <roadwork/geo.h>

#include "roadwork_map/model.h"

class OGRGeometry;
class OGRPolygon;

namespace roadwork::map {

// A tangent plane (metres east/north) at a point, for measuring sites (km scale).
class MetricFrame {
 public:
  explicit MetricFrame(const LonLat& at);
  Vec2 to_metres(const LonLat& p) const { return frame_.from_lonlat(p); }
  LonLat to_lonlat(const Vec2& m) const { return frame_.to_lonlat(m); }
  Polyline to_metres(const Ring& r) const;

 private:
  geo::LocalFrame frame_;
};

// The area centroid of a ring (the vertices' mean for one without area).
LonLat centroid(const Ring& r);

// Empty when `r` is a valid simple polygon; else why not ("self-intersection at ...").
std::string ring_problem(const Ring& r);

struct Overlap {
  double intersection_m2 = 0.0;
  double iou = 0.0;           // of the buffered polygons
  double share_of_smaller = 0.0;
};
// Both rings grown by `buffer_m`, in metres around a's centroid.
Overlap buffered_overlap(const Ring& a, const Ring& b, double buffer_m);

// Shortest distance (m) from a point to a polyline, in the frame given.
double distance_to_polyline(const Vec2& p, const Polyline& line);
// Distance (m) between two points.
double distance_m(const LonLat& a, const LonLat& b);

// OGR (GEOS) polygons for the library's metric work: a ring (without closing point) as an
// OGRPolygon, and the area of a polygon, multipolygon or collection (0 for anything else).
std::unique_ptr<OGRPolygon> ogr_polygon(const Polyline& ring);
double ogr_area(const OGRGeometry* g);

}  // namespace roadwork::map
