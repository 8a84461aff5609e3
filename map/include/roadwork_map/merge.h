// Fleet merge: reports of the same site from many vehicles and drives become one map site.
//
// Per drive, in one write transaction: every report is checked (a valid, simple polygon with
// absolute times), matched against the stored sites near it by overlap in metres, and either
// added to the best matching site as an observation or stored as a new site. Then every site
// the drive's track passed within `pass_range_m`, that the drive did not report, becomes gone.
#pragma once

#include <string>
#include <vector>

#include "roadwork_map/model.h"
#include "roadwork_map/store.h"

namespace roadwork::map {

struct MergeOptions {
  // Outlines are grown by this much before overlap is measured: a row of barriers is a thin
  // polygon, and two drives' outlines of it may not overlap at all without it.
  double match_buffer_m = 1.0;
  // A report belongs to a site when the buffered overlap covers this share of the smaller one.
  double match_min_overlap = 0.3;
  // The same site with a different outline: buffered IoU with the current outline below this.
  double changed_below_iou = 0.75;
  // A site is passed (and, unreported, gone) when every vertex of its outline came within this
  // distance of the drive's track: the LiDAR saw all of it.
  double pass_range_m = 30.0;
};

struct IngestSummary {
  int reports = 0;
  int new_sites = 0;
  int confirmed = 0;  // observations that confirmed a site's outline
  int changed = 0;    // observations that changed it
  int duplicates = 0;  // reports already stored (the same drive ingested again)
  int gone = 0;        // sites this drive passed without reporting them
  std::vector<std::int64_t> site_ids;  // per report (in first-seen order), its site; 0 for a duplicate
};

// Throws MapError (naming the report's source) for an invalid report, before anything is
// written; a store failure rolls the whole drive back.
IngestSummary ingest_drive(Store& store, const DriveReport& drive, const MergeOptions& options = {});

// A report's problems, empty when it can be ingested: outline with < 3 points, not closed into
// a simple polygon (self-intersecting), non-finite coordinates, times missing or reversed.
std::string report_problem(const Report& r);

}  // namespace roadwork::map
