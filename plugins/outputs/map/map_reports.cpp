#include "map_reports.h"

#include <roadwork/geo.h>
#include <roadwork/geometry.h>

#include "roadwork_geojson.h"

namespace roadwork::outputs {

map::Report map_report(const Roadwork& rw, DriveClock& clock, double degenerate_buffer_m) {
  const geo::LocalFrame frame(rw.origin);
  map::Report r;
  r.roadwork_id = static_cast<std::int64_t>(rw.id);
  r.first_seen = clock.utc_micros(rw.first_seen);
  r.last_seen = clock.utc_micros(rw.last_seen);
  r.vehicle = clock.vehicle();
  r.drive = clock.drive();  // after the first time: sensor time can name the drive
  const Polyline hull = rw.hull_world.empty() ? geometry::convex_hull(rw.outline_world) : rw.hull_world;
  for (const auto& p : make_valid_ring(hull, degenerate_buffer_m).ring) r.outline.push_back(frame.to_lonlat(p));
  r.start = frame.to_lonlat(rw.start_world);
  r.end = frame.to_lonlat(rw.end_world);
  r.far_corner = frame.to_lonlat(rw.far_corner_world);
  r.length_m = rw.length_m;
  r.depth_m = rw.depth_m;
  r.objects = rw.class_counts;
  r.source = clock.vehicle() + " roadwork #" + std::to_string(rw.id);
  return r;
}

}  // namespace roadwork::outputs
