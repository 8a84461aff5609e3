// A finished roadwork of the runtime (local frame, sensor time) as a map report (lon/lat, UTC).
#pragma once

#include <roadwork/messages.h>
#include <roadwork_map/model.h>

#include "drive_clock.h"

namespace roadwork::outputs {

// The hull (or, without one, the outline's hull) in lon/lat, made a valid polygon the way
// output.geojson does (a rectangle of `degenerate_buffer_m` around a degenerate one). Needs
// rw.has_origin.
map::Report map_report(const Roadwork& rw, DriveClock& clock, double degenerate_buffer_m);

}  // namespace roadwork::outputs
