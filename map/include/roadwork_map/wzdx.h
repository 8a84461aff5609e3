// The map's current sites as a WZDx 4.2 Work Zone Feed (the U.S. DOT's Work Zone Data Exchange),
// the format traffic authorities and navigation services read.
//
//   WzdxOptions o;  o.publisher = "City of X";
//   write_file_atomically(path, json_text(wzdx_feed(store->all_sites(), o), 2));  // site_json.h
//
// One RoadEventFeature per current site: not gone (a vehicle found nothing there) and not stale
// (its last sighting is older than the end-date horizon, so its end date would be past). Each has
// event_type "work-zone", a LineString from the site's start to its end reference point, start and
// end dates from the observations and every verified flag false: a passing vehicle estimates a
// work zone, it does not confirm its plan. Valid against the official schemas (tests/map/
// validate_wzdx.py checks every feed the tests write).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "roadwork_map/model.h"

namespace roadwork::map {

struct WzdxOptions {
  std::string publisher = "roadwork fleet map";  // feed_info.publisher
  std::string organization_name;                 // the data source's; the publisher when empty
  std::string data_source_id = "roadwork-fleet-map";
  std::string contact_name;   // omitted when empty
  std::string contact_email;  // omitted when empty
  // Every site's core_details.road_names: the map does not know which road a site is on, so
  // without this the feed says "unknown" (the schema needs at least one name).
  std::vector<std::string> road_names;
  // core_details.direction, one of Direction.json's values. A site's outline does not say which
  // carriageway's traffic it affects, so "unknown" unless the publisher knows better.
  std::string direction = "unknown";
  // end_date = the last observation + this. The schema requires an end date and no vehicle can
  // see one; this horizon is how long the publisher trusts a sighting (is_end_date_verified false).
  double end_date_horizon_days = 14.0;
  // A site that is not gone but was last seen longer ago than the horizon is stale: nobody has
  // confirmed it for longer than the publisher trusts a sighting, and its end date would lie in
  // the past. Left out unless this is set (a feed of old, recorded drives); then it is published
  // with that past end date, which tells a consumer the work zone is presumed over.
  bool include_stale = false;
  int update_frequency_s = 0;  // feed_info.update_frequency, omitted when 0
  // feed_info.license: WZDx allows only CC0 there; whether the data is released so is the
  // publisher's decision, so it is stated only when asked.
  bool cc0_license = false;
  // feed_info.update_date, and the "now" that staleness is judged against; the time of the call
  // when 0.
  UtcMicros update_date = 0;
};

// Empty when `o` can make a valid feed; else what is wrong ("direction 'north': expected one of ...").
std::string wzdx_options_problem(const WzdxOptions& o);

// The feed of the sites that are current (neither gone nor stale, see include_stale), in the
// order given. Throws MapError for bad options (wzdx_options_problem) or a published site whose
// coordinates are not finite lon/lat, naming the site.
nlohmann::ordered_json wzdx_feed(const std::vector<Site>& sites, const WzdxOptions& o);

// The RoadEventFeature id of a site: a name-based UUID (RFC 4122 version 5) of the data source
// and the store's site id, so a site keeps its id in every feed while it stays in the store.
std::string wzdx_event_id(const std::string& data_source_id, std::int64_t site_id);

// The WZDx direction values (Direction.json).
const std::vector<std::string>& wzdx_directions();

}  // namespace roadwork::map
