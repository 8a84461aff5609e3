// The WZDx 4.2 feed and the site JSON, built from sites made here, and `roadwork map wzdx` on a
// GeoPackage store. Every feed written lands in <build>/tests/map_feeds/, which map_wzdx_schema
// (validate_wzdx.py) then checks against the official schemas; the checks here are the ones
// a schema cannot make: that the feed says what the sites say.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <roadwork/output_file.h>

#include "roadwork_map/geometry.h"
#include "roadwork_map/site_json.h"
#include "roadwork_map/store.h"
#include "roadwork_map/wzdx.h"
#include "run_command.h"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace roadwork::map;

namespace {

const std::string kFeedDir = ROADWORK_BINARY_DIR "/tests/map_feeds";
const std::string kMapCli = ROADWORK_BINARY_DIR "/bin/roadwork-map";
const LonLat kOrigin{13.29, 52.45};
constexpr UtcMicros kDay = 86400 * kMicrosPerSecond;

UtcMicros utc(const char* text) {
  UtcMicros t = 0;
  EXPECT_TRUE(parse_utc(text, &t)) << text;
  return t;
}

// A site `length` m long and `depth` m deep whose start lies `east` m east of the origin, the road
// running east: outline counter-clockwise, reference points on it.
Site make_site(std::int64_t id, SiteState state, double east, double length = 40.0, double depth = 3.0) {
  const MetricFrame frame(kOrigin);
  auto at = [&](double x, double y) { return frame.to_lonlat(roadwork::Vec2(east + x, y)); };
  Site s;
  s.id = id;
  s.state = state;
  s.outline = {at(0, 2), at(length, 2), at(length, 2 + depth), at(0, 2 + depth)};
  s.start = at(0, 2);
  s.end = at(length, 2);
  s.far_corner = at(length, 2 + depth);
  s.length_m = length;
  s.depth_m = depth;
  s.objects = {{2, 12, 1, 0}};
  s.first_seen = utc("2026-11-30T08:15:00Z");
  s.last_seen = utc("2026-12-21T16:40:12.5Z");
  s.observation_count = 3;
  s.drive_count = 2;
  s.last_vehicle = "car-b";
  if (state == SiteState::kGone) s.gone_since = utc("2026-12-22T09:00:00Z");
  return s;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Writes the feed where the schema test finds it, and returns it as parsed from the file.
json write_feed(const std::string& name, const nlohmann::ordered_json& feed) {
  fs::create_directories(kFeedDir);
  const std::string path = kFeedDir + "/" + name;
  const auto status = roadwork::write_file_atomically(path, json_text(feed, 2));
  EXPECT_TRUE(status.is_ok()) << status.message();
  return json::parse(slurp(path));
}

WzdxOptions fixed_options() {
  WzdxOptions o;
  o.update_date = utc("2026-12-22T10:00:00Z");
  return o;
}

void expect_position(const json& pos, const LonLat& p) {
  ASSERT_EQ(pos.size(), 2u);
  EXPECT_NEAR(pos[0].get<double>(), p.lon, 1e-7);
  EXPECT_NEAR(pos[1].get<double>(), p.lat, 1e-7);
}

bool looks_like_uuid_v5(const std::string& id) {
  static const std::regex kUuid("[0-9a-f]{8}-[0-9a-f]{4}-5[0-9a-f]{3}-[89ab][0-9a-f]{3}-[0-9a-f]{12}");
  return std::regex_match(id, kUuid);
}

}  // namespace

TEST(WzdxFeed, OneSiteIsOneWorkZoneWithItsDatesLineAndUnverifiedFlags) {
  const Site s = make_site(42, SiteState::kConfirmed, 100.0);
  const json feed = write_feed("one_site.geojson", wzdx_feed({s}, fixed_options()));

  EXPECT_EQ(feed["type"], "FeatureCollection");
  const json& info = feed["feed_info"];
  EXPECT_EQ(info["version"], "4.2");
  EXPECT_EQ(info["publisher"], "roadwork fleet map");
  EXPECT_EQ(info["update_date"], "2026-12-22T10:00:00Z");
  EXPECT_FALSE(info.contains("license"));  // CC0 only when the publisher says so
  ASSERT_EQ(info["data_sources"].size(), 1u);
  EXPECT_EQ(info["data_sources"][0]["data_source_id"], "roadwork-fleet-map");
  EXPECT_EQ(info["data_sources"][0]["organization_name"], "roadwork fleet map");
  EXPECT_EQ(info["data_sources"][0]["update_date"], "2026-12-21T16:40:12.500000Z");

  ASSERT_EQ(feed["features"].size(), 1u);
  const json& f = feed["features"][0];
  EXPECT_EQ(f["type"], "Feature");
  EXPECT_EQ(f["id"], wzdx_event_id("roadwork-fleet-map", 42));
  EXPECT_TRUE(looks_like_uuid_v5(f["id"])) << f["id"];

  const json& p = f["properties"];
  const json& core = p["core_details"];
  EXPECT_EQ(core["event_type"], "work-zone");
  EXPECT_EQ(core["data_source_id"], "roadwork-fleet-map");
  EXPECT_EQ(core["road_names"], json::array({"unknown"}));
  EXPECT_EQ(core["direction"], "unknown");
  EXPECT_EQ(core["name"], "roadwork map site 42");
  const std::string description = core["description"];
  EXPECT_NE(description.find("2 barriers, 12 traffic cones, 1 pass-left panel"), std::string::npos) << description;
  EXPECT_NE(description.find("40 m long, 3.0 m deep"), std::string::npos) << description;
  EXPECT_NE(description.find("2 drives (3 observations), state confirmed"), std::string::npos) << description;
  EXPECT_NE(description.find("by car-b"), std::string::npos) << description;

  EXPECT_EQ(p["start_date"], "2026-11-30T08:15:00Z");
  EXPECT_EQ(p["end_date"], format_utc(s.last_seen + 14 * kDay));
  for (const char* flag : {"is_start_date_verified", "is_end_date_verified", "is_start_position_verified",
                           "is_end_position_verified"})
    EXPECT_EQ(p[flag], false) << flag;
  EXPECT_EQ(p["vehicle_impact"], "unknown");
  EXPECT_EQ(p["location_method"], "channel-device-method");

  ASSERT_EQ(f["geometry"]["type"], "LineString");
  ASSERT_EQ(f["geometry"]["coordinates"].size(), 2u);
  expect_position(f["geometry"]["coordinates"][0], s.start);
  expect_position(f["geometry"]["coordinates"][1], s.end);
  EXPECT_NEAR(distance_m(s.start, s.end), 40.0, 0.01);
  // bbox: [west, south, east, north] of the geometry.
  const json& bbox = f["bbox"];
  ASSERT_EQ(bbox.size(), 4u);
  EXPECT_NEAR(bbox[0].get<double>(), std::min(s.start.lon, s.end.lon), 1e-7);
  EXPECT_NEAR(bbox[2].get<double>(), std::max(s.start.lon, s.end.lon), 1e-7);
  EXPECT_LE(bbox[1].get<double>(), bbox[3].get<double>());
  EXPECT_EQ(feed["bbox"], bbox);
}

TEST(WzdxFeed, IdsAreStablePerSiteAndMatchRfc4122Version5) {
  // Known answers from an independent implementation (Python's uuid.uuid5 with NAMESPACE_URL);
  // the long name spans two SHA-1 blocks.
  EXPECT_EQ(wzdx_event_id("roadwork-fleet-map", 1), "1ca6f210-e559-57bd-af0c-6bce7a4ab87e");
  EXPECT_EQ(wzdx_event_id("roadwork-fleet-map", 42), "b3a480b6-aced-574b-8600-a6db319a083e");
  EXPECT_EQ(wzdx_event_id(std::string(80, 'x'), 7), "3342131d-ae32-5ae1-a608-109f0bc152fc");

  // The same site gets the same id in a later feed, whatever else changed.
  Site s = make_site(5, SiteState::kNew, 0.0);
  const auto first = wzdx_feed({s}, fixed_options());
  s.state = SiteState::kChanged;
  s.last_seen += kDay;
  s.outline[2].lat += 1e-5;
  WzdxOptions later = fixed_options();
  later.update_date += kDay;
  const auto second = wzdx_feed({s, make_site(6, SiteState::kNew, 200.0)}, later);
  EXPECT_EQ(first["features"][0]["id"], second["features"][0]["id"]);
  EXPECT_NE(second["features"][0]["id"], second["features"][1]["id"]);
}

TEST(WzdxFeed, GoneSitesAreLeftOutAndTheBoxCoversTheRest) {
  const std::vector<Site> sites = {make_site(1, SiteState::kNew, 0.0), make_site(2, SiteState::kConfirmed, 100.0),
                                   make_site(3, SiteState::kChanged, 300.0, 60.0, 4.5),
                                   make_site(4, SiteState::kGone, 1000.0)};
  WzdxOptions o = fixed_options();
  o.publisher = "Bezirksamt Steglitz-Zehlendorf";
  o.organization_name = "roadwork fleet of the Bezirksamt";
  o.contact_name = "Verkehrslenkung";
  o.contact_email = "verkehr@example.org";
  o.road_names = {"Unter den Eichen", "B 1"};
  o.direction = "eastbound";
  o.end_date_horizon_days = 3.5;
  o.update_frequency_s = 300;
  o.cc0_license = true;
  const json feed = write_feed("states.geojson", wzdx_feed(sites, o));

  ASSERT_EQ(feed["features"].size(), 3u);
  std::vector<std::string> ids;
  for (const auto& f : feed["features"]) ids.push_back(f["id"]);
  EXPECT_EQ(ids, (std::vector<std::string>{wzdx_event_id(o.data_source_id, 1), wzdx_event_id(o.data_source_id, 2),
                                           wzdx_event_id(o.data_source_id, 3)}));
  const json& info = feed["feed_info"];
  EXPECT_EQ(info["publisher"], "Bezirksamt Steglitz-Zehlendorf");
  EXPECT_EQ(info["license"], "https://creativecommons.org/publicdomain/zero/1.0/");
  EXPECT_EQ(info["update_frequency"], 300);
  EXPECT_EQ(info["contact_email"], "verkehr@example.org");
  EXPECT_EQ(info["data_sources"][0]["organization_name"], "roadwork fleet of the Bezirksamt");
  for (const auto& f : feed["features"]) {
    EXPECT_EQ(f["properties"]["core_details"]["road_names"], json::array({"Unter den Eichen", "B 1"}));
    EXPECT_EQ(f["properties"]["core_details"]["direction"], "eastbound");
    EXPECT_EQ(f["properties"]["end_date"], format_utc(sites[0].last_seen + 3 * kDay + kDay / 2));
  }
  EXPECT_NE(feed["features"][2]["properties"]["core_details"]["description"].get<std::string>().find("state changed"),
            std::string::npos);

  // The feed's box ends at the changed site's end (360 m east), not at the gone one (1 km east).
  const json& bbox = feed["bbox"];
  EXPECT_NEAR(bbox[0].get<double>(), sites[0].start.lon, 1e-7);
  EXPECT_NEAR(bbox[2].get<double>(), sites[2].end.lon, 1e-7);
  EXPECT_LT(bbox[2].get<double>(), sites[3].start.lon);
}

TEST(WzdxFeed, ShortAndDegenerateOutlinesStillGiveAValidGeometry) {
  // Start and end the same point (one panel seen head-on), the outline 1.5 m wide: the line runs
  // between the outline's farthest vertices.
  Site short_site = make_site(7, SiteState::kNew, 0.0, 1.5, 0.4);
  short_site.end = short_site.start;
  // Everything in one point (a single cone): a MultiPoint of that point.
  Site point_site = make_site(8, SiteState::kNew, 50.0, 0.0, 0.0);
  point_site.end = point_site.start;
  point_site.outline = {point_site.start, point_site.start, point_site.start};
  // No outline at all, start and end apart: the line from start to end needs no outline.
  Site no_outline = make_site(9, SiteState::kNew, 80.0, 5.0);
  no_outline.outline.clear();

  const json feed = write_feed("degenerate.geojson", wzdx_feed({short_site, point_site, no_outline}, fixed_options()));
  ASSERT_EQ(feed["features"].size(), 3u);

  const json& line = feed["features"][0]["geometry"];
  ASSERT_EQ(line["type"], "LineString");
  ASSERT_EQ(line["coordinates"].size(), 2u);
  const LonLat a{line["coordinates"][0][0], line["coordinates"][0][1]};
  const LonLat b{line["coordinates"][1][0], line["coordinates"][1][1]};
  EXPECT_NEAR(distance_m(a, b), std::hypot(1.5, 0.4), 0.01);  // the outline's diagonal

  const json& point = feed["features"][1]["geometry"];
  ASSERT_EQ(point["type"], "MultiPoint");
  ASSERT_EQ(point["coordinates"].size(), 1u);
  expect_position(point["coordinates"][0], point_site.start);

  const json& plain = feed["features"][2]["geometry"];
  ASSERT_EQ(plain["type"], "LineString");
  expect_position(plain["coordinates"][1], no_outline.end);
}

TEST(WzdxFeed, AnEmptyMapIsAnEmptyFeed) {
  const json feed = write_feed("empty.geojson", wzdx_feed({}, fixed_options()));
  EXPECT_EQ(feed["features"], json::array());
  EXPECT_FALSE(feed.contains("bbox"));
  EXPECT_FALSE(feed["feed_info"]["data_sources"][0].contains("update_date"));
}

TEST(WzdxFeed, BadOptionsAndBadSitesAreRefusedByName) {
  WzdxOptions o = fixed_options();
  o.direction = "north";
  EXPECT_NE(wzdx_options_problem(o).find("direction 'north'"), std::string::npos);
  try {
    wzdx_feed({make_site(1, SiteState::kNew, 0)}, o);
    FAIL() << "a bad direction made a feed";
  } catch (const MapError& e) {
    EXPECT_NE(std::string(e.what()).find("northbound"), std::string::npos) << e.what();
  }
  o = fixed_options();
  o.end_date_horizon_days = -1;
  EXPECT_FALSE(wzdx_options_problem(o).empty());
  o = fixed_options();
  o.road_names = {""};
  EXPECT_FALSE(wzdx_options_problem(o).empty());
  EXPECT_TRUE(wzdx_options_problem(fixed_options()).empty());

  Site broken = make_site(13, SiteState::kConfirmed, 0);
  broken.end.lat = std::nan("");
  try {
    wzdx_feed({make_site(1, SiteState::kNew, 0), broken}, fixed_options());
    FAIL() << "a NaN coordinate made a feed";
  } catch (const MapError& e) {
    EXPECT_NE(std::string(e.what()).find("site 13"), std::string::npos) << e.what();
  }
  // A gone site is not in the feed, so its coordinates do not matter.
  broken.state = SiteState::kGone;
  EXPECT_EQ(wzdx_feed({broken}, fixed_options())["features"].size(), 0u);
}

TEST(WzdxFeed, StaleSitesAreLeftOutUnlessAskedFor) {
  const WzdxOptions o = fixed_options();  // now = 2026-12-22T10:00:00Z, horizon 14 days
  Site current = make_site(1, SiteState::kConfirmed, 0.0);
  current.last_seen = o.update_date - 13 * kDay;
  Site at_horizon = make_site(2, SiteState::kNew, 100.0);
  at_horizon.last_seen = o.update_date - 14 * kDay;  // its end date is now: still current
  Site stale = make_site(3, SiteState::kChanged, 1000.0);
  stale.first_seen = utc("2026-10-01T07:00:00Z");
  stale.last_seen = o.update_date - 14 * kDay - kMicrosPerSecond;
  Site gone = make_site(4, SiteState::kGone, 2000.0);
  gone.last_seen = o.update_date - kDay;
  const std::vector<Site> sites = {current, at_horizon, stale, gone};

  const auto feed = wzdx_feed(sites, o);
  ASSERT_EQ(feed["features"].size(), 2u);
  EXPECT_EQ(feed["features"][0]["id"], wzdx_event_id(o.data_source_id, 1));
  EXPECT_EQ(feed["features"][1]["id"], wzdx_event_id(o.data_source_id, 2));
  EXPECT_EQ(feed["features"][1]["properties"]["end_date"], format_utc(o.update_date));
  // The newest sighting and the box are those of the published sites only.
  EXPECT_EQ(feed["feed_info"]["data_sources"][0]["update_date"], format_utc(current.last_seen));
  EXPECT_LT(feed["bbox"][2].get<double>(), stale.start.lon);

  // A longer horizon makes the stale site current again, with a future end date.
  WzdxOptions longer = o;
  longer.end_date_horizon_days = 30;
  EXPECT_EQ(wzdx_feed(sites, longer)["features"].size(), 3u);

  // Asked for, the stale site is published with its end date in the past; the gone one never.
  WzdxOptions with_stale = o;
  with_stale.include_stale = true;
  const json all = write_feed("stale.geojson", wzdx_feed(sites, with_stale));
  ASSERT_EQ(all["features"].size(), 3u);
  const json& old = all["features"][2];
  EXPECT_EQ(old["id"], wzdx_event_id(o.data_source_id, 3));
  EXPECT_EQ(old["properties"]["start_date"], "2026-10-01T07:00:00Z");
  EXPECT_EQ(old["properties"]["end_date"], format_utc(o.update_date - kMicrosPerSecond));
  EXPECT_NEAR(all["bbox"][2].get<double>(), stale.end.lon, 1e-7);

  // Only stale sites: an empty feed, as for an empty map.
  const auto none = wzdx_feed({stale}, o);
  EXPECT_EQ(none["features"].size(), 0u);
  EXPECT_FALSE(none.contains("bbox"));
  EXPECT_FALSE(none["feed_info"]["data_sources"][0].contains("update_date"));
}

TEST(WzdxFeed, InvalidUtf8InNamesIsReplacedNotFatal) {
  // A vehicle name read from a report file with a stray Latin-1 byte.
  Site s = make_site(21, SiteState::kConfirmed, 0.0);
  s.last_vehicle = "car\xff";
  const auto feed = wzdx_feed({s}, fixed_options());
  // nlohmann's plain dump refuses it; that is what would abort the command or fail the answer.
  EXPECT_THROW((void)feed.dump(), nlohmann::json::type_error);
  const std::string text = json_text(feed);
  EXPECT_NE(text.find("by car\xEF\xBF\xBD."), std::string::npos) << text;  // U+FFFD
  EXPECT_EQ(text.find('\xff'), std::string::npos);
  const json back = write_feed("bad_utf8.geojson", feed);
  EXPECT_EQ(back["features"][0]["id"], wzdx_event_id("roadwork-fleet-map", 21));

  const std::string sites = json_text(sites_geojson({s}), 2);
  EXPECT_EQ(json::parse(sites)["features"][0]["properties"]["last_vehicle"], "car\xEF\xBF\xBD");

  // A cut-off multi-byte sequence in an observation's vehicle and drive, and in a track.
  Observation o;
  o.id = 1;
  o.site_id = 21;
  o.report.vehicle = "van-\xc3";
  o.report.drive = "drive \xe2\x82";
  o.report.first_seen = o.report.last_seen = s.first_seen;
  o.report.outline = s.outline;
  const json h = json::parse(json_text(site_history_json(s, {o}, {})));
  EXPECT_EQ(h["observations"][0]["vehicle"], "van-\xEF\xBF\xBD");
  EXPECT_EQ(h["observations"][0]["drive"].get<std::string>().rfind("drive ", 0), 0u);
  Track t;
  t.vehicle = "van-\xc3";
  t.drive = "d";
  t.points = {s.start, s.end};
  t.times = {s.first_seen, s.last_seen};
  EXPECT_EQ(json::parse(json_text(tracks_geojson({t})))["features"][0]["properties"]["vehicle"], "van-\xEF\xBF\xBD");
}

TEST(SiteJson, SitesAreClosedPolygonsWithTheirStateDatesAndCounts) {
  Site gone = make_site(4, SiteState::kGone, 500.0);
  Site single = make_site(5, SiteState::kNew, 600.0);
  single.outline = {single.start};
  Site pair = make_site(6, SiteState::kNew, 700.0);
  pair.outline = {pair.start, pair.end, pair.start};
  const json out = json::parse(sites_geojson({make_site(3, SiteState::kConfirmed, 0.0), gone, single, pair}).dump());

  EXPECT_EQ(out["type"], "FeatureCollection");
  ASSERT_EQ(out["features"].size(), 4u);
  const json& f = out["features"][0];
  EXPECT_EQ(f["id"], 3);
  ASSERT_EQ(f["geometry"]["type"], "Polygon");
  const json& ring = f["geometry"]["coordinates"][0];
  ASSERT_EQ(ring.size(), 5u);  // four corners, closed
  EXPECT_EQ(ring.front(), ring.back());
  const json& p = f["properties"];
  EXPECT_EQ(p["state"], "confirmed");
  EXPECT_EQ(p["first_seen"], "2026-11-30T08:15:00Z");
  EXPECT_EQ(p["last_seen"], "2026-12-21T16:40:12.500000Z");
  EXPECT_TRUE(p["gone_since"].is_null());
  EXPECT_EQ(p["observation_count"], 3);
  EXPECT_EQ(p["drive_count"], 2);
  EXPECT_EQ(p["last_vehicle"], "car-b");
  EXPECT_DOUBLE_EQ(p["length_m"].get<double>(), 40.0);
  EXPECT_EQ(p["objects"], (json{{"barrier", 2}, {"traffic_cone", 12}, {"panel_pass_left", 1}, {"panel_pass_right", 0}}));
  expect_position(p["start"], make_site(3, SiteState::kConfirmed, 0.0).start);

  EXPECT_EQ(out["features"][1]["properties"]["state"], "gone");
  EXPECT_EQ(out["features"][1]["properties"]["gone_since"], "2026-12-22T09:00:00Z");
  EXPECT_EQ(out["features"][2]["geometry"]["type"], "Point");
  EXPECT_EQ(out["features"][3]["geometry"]["type"], "LineString");
  EXPECT_EQ(out["features"][3]["geometry"]["coordinates"].size(), 2u);
}

TEST(SiteJson, HistoryListsObservationsAndPassesAndTracksAreLines) {
  const Site s = make_site(9, SiteState::kGone, 0.0);
  Observation o;
  o.id = 17;
  o.site_id = 9;
  o.report.vehicle = "car-a";
  o.report.drive = "2026-11-30T08:00:00Z";
  o.report.roadwork_id = 3;
  o.report.first_seen = utc("2026-11-30T08:15:00Z");
  o.report.last_seen = utc("2026-11-30T08:15:20Z");
  o.report.outline = s.outline;
  o.report.objects = {{0, 7, 0, 1}};
  o.report.source = "runs/a/roadworks.geojson#roadwork-3";
  Pass pass{9, "car-c", "2026-12-22T08:40:00Z", utc("2026-12-22T09:00:00Z")};
  const json h = json::parse(site_history_json(s, {o}, {pass}).dump());
  EXPECT_EQ(h["site"]["id"], 9);
  ASSERT_EQ(h["observations"].size(), 1u);
  EXPECT_EQ(h["observations"][0]["vehicle"], "car-a");
  EXPECT_EQ(h["observations"][0]["drive"], "2026-11-30T08:00:00Z");
  EXPECT_EQ(h["observations"][0]["last_seen"], "2026-11-30T08:15:20Z");
  EXPECT_EQ(h["observations"][0]["objects"]["traffic_cone"], 7);
  EXPECT_EQ(h["observations"][0]["outline"]["type"], "Polygon");
  EXPECT_EQ(h["observations"][0]["source"], "runs/a/roadworks.geojson#roadwork-3");
  ASSERT_EQ(h["passes"].size(), 1u);
  EXPECT_EQ(h["passes"][0], (json{{"vehicle", "car-c"}, {"drive", "2026-12-22T08:40:00Z"}, {"time", "2026-12-22T09:00:00Z"}}));

  Track t;
  t.vehicle = "car-a";
  t.drive = "d1";
  t.points = {s.start, s.end, s.far_corner};
  t.times = {utc("2026-11-30T08:15:00Z"), utc("2026-11-30T08:15:05Z"), utc("2026-11-30T08:15:09Z")};
  Track lone = t;
  lone.points = {s.start};
  lone.times = {t.times[0]};
  Track empty;
  const json tracks = json::parse(tracks_geojson({t, lone, empty}).dump());
  ASSERT_EQ(tracks["features"].size(), 2u);  // the empty track draws nothing
  EXPECT_EQ(tracks["features"][0]["geometry"]["type"], "LineString");
  EXPECT_EQ(tracks["features"][0]["geometry"]["coordinates"].size(), 3u);
  EXPECT_EQ(tracks["features"][0]["properties"]["start_time"], "2026-11-30T08:15:00Z");
  EXPECT_EQ(tracks["features"][0]["properties"]["end_time"], "2026-11-30T08:15:09Z");
  EXPECT_EQ(tracks["features"][1]["geometry"]["type"], "Point");
}

// ---- roadwork map wzdx -------------------------------------------------------------------------

namespace {

class WzdxCli : public ::testing::Test {
 protected:
  void SetUp() override {
    work_ = fs::path(ROADWORK_BINARY_DIR) / "tests" / "map_wzdx_cli" /
            ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(work_);
    fs::create_directories(work_);
  }
  std::string path(const std::string& name) const { return (work_ / name).string(); }
  rwtest::CommandRun run(const std::string& args) {
    return rwtest::run_command(kMapCli + " wzdx " + args, path("log.txt"));
  }

  // A GeoPackage map of four sites (one gone), each with its observations.
  std::string make_store() {
    return make_store({make_site(0, SiteState::kNew, 0.0), make_site(0, SiteState::kConfirmed, 100.0),
                       make_site(0, SiteState::kChanged, 200.0), make_site(0, SiteState::kGone, 300.0)});
  }

  // A GeoPackage map of these sites, each with one observation.
  std::string make_store(const std::vector<Site>& sites) {
    const std::string store_path = path("map.gpkg");
    auto store = open_geopackage(store_path, true);
    BBox area = bbox_of(sites.front().outline);
    area = expand(area, 1000.0);
    WriteTransaction tx(*store, area);
    for (auto s : sites) {
      const std::int64_t id = store->insert_site(s);
      ids_.push_back(id);
      Report r;
      r.vehicle = "car-a";
      r.drive = "2026-11-30T08:00:00Z";
      r.roadwork_id = id;
      r.first_seen = s.first_seen;
      r.last_seen = s.first_seen + 20 * kMicrosPerSecond;
      r.outline = s.outline;
      r.start = s.start;
      r.end = s.end;
      r.far_corner = s.far_corner;
      r.objects = s.objects;
      r.source = "feed_test";
      store->insert_observation(id, r);
    }
    tx.commit();
    sites_ = sites;
    return store_path;
  }

  fs::path work_;
  std::vector<std::int64_t> ids_;
  std::vector<Site> sites_;
};

}  // namespace

TEST_F(WzdxCli, WritesTheFeedOfTheStoresCurrentSites) {
  const std::string store = make_store();
  const std::string out = kFeedDir + "/cli.geojson";
  fs::create_directories(kFeedDir);
  fs::remove(out);
  // The sites' dates are fixed, so they are stale once a week has passed: --include-stale keeps
  // this test's feed the same whenever it runs (StaleSitesAreLeftOut tests the default).
  const auto r = run("--map " + store + " -o " + out + " --publisher 'Test City' --road-name 'Unter den Eichen'" +
                     " --direction westbound --end-horizon-days 7 --update-frequency 600 --include-stale");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("3 road events"), std::string::npos) << r.output;

  const json feed = json::parse(slurp(out));
  EXPECT_EQ(feed["feed_info"]["publisher"], "Test City");
  EXPECT_EQ(feed["feed_info"]["update_frequency"], 600);
  ASSERT_EQ(feed["features"].size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    const json& f = feed["features"][i];
    EXPECT_EQ(f["id"], wzdx_event_id("roadwork-fleet-map", ids_[i]));
    EXPECT_EQ(f["properties"]["core_details"]["road_names"], json::array({"Unter den Eichen"}));
    EXPECT_EQ(f["properties"]["core_details"]["direction"], "westbound");
    EXPECT_EQ(f["properties"]["start_date"], format_utc(sites_[i].first_seen));
    EXPECT_EQ(f["properties"]["end_date"], format_utc(sites_[i].last_seen + 7 * kDay));
    expect_position(f["geometry"]["coordinates"][0], sites_[i].start);
    expect_position(f["geometry"]["coordinates"][1], sites_[i].end);
  }
  // Atomic: no temporary file is left beside it.
  EXPECT_FALSE(fs::exists(roadwork::temporary_path_for(out)));

  // The help names the command and its options.
  const auto help = run("--help");
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.output.find("--end-horizon-days"), std::string::npos);
  EXPECT_NE(help.output.find("--include-stale"), std::string::npos);
}

TEST_F(WzdxCli, StaleSitesAreLeftOutAndBadUtf8IsNoCrash) {
  // Dates relative to now, as the command judges staleness against the time it runs.
  const UtcMicros now = utc_now();
  Site recent = make_site(0, SiteState::kConfirmed, 0.0);
  recent.first_seen = now - 20 * kDay;
  recent.last_seen = now - 2 * kDay;
  recent.last_vehicle = "car\xff";  // not UTF-8: a Latin-1 byte from a report file
  Site stale = make_site(0, SiteState::kNew, 100.0);
  stale.first_seen = now - 40 * kDay;
  stale.last_seen = now - 30 * kDay;
  const std::string store = make_store({recent, stale});
  const std::string out = path("feed.geojson");

  auto r = run("--map " + store + " -o " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("1 road events"), std::string::npos) << r.output;
  json feed = json::parse(slurp(out));
  ASSERT_EQ(feed["features"].size(), 1u);
  EXPECT_EQ(feed["features"][0]["id"], wzdx_event_id("roadwork-fleet-map", ids_[0]));
  const std::string description = feed["features"][0]["properties"]["core_details"]["description"];
  EXPECT_NE(description.find("by car\xEF\xBF\xBD."), std::string::npos) << description;

  r = run("--map " + store + " -o " + out + " --include-stale");
  ASSERT_EQ(r.code, 0) << r.output;
  feed = json::parse(slurp(out));
  ASSERT_EQ(feed["features"].size(), 2u);
  UtcMicros end = 0;
  ASSERT_TRUE(parse_utc(feed["features"][1]["properties"]["end_date"], &end));
  EXPECT_LT(end, now);  // published, but honestly over

  // A horizon long enough brings it back as current.
  r = run("--map " + store + " -o " + out + " --end-horizon-days 31");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(json::parse(slurp(out))["features"].size(), 2u);
}

TEST_F(WzdxCli, BadUsageAndBadStoresExitTwoWithAMessage) {
  const std::string out = path("feed.geojson");
  auto r = run("-o " + out);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--map STORE is required"), std::string::npos) << r.output;

  const std::string store = make_store();
  r = run("--map " + store);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("-o FILE is required"), std::string::npos) << r.output;

  r = run("--map " + store + " -o " + out + " --direction north");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("direction 'north'"), std::string::npos) << r.output;

  r = run("--map " + store + " -o " + out + " --update-frequency soon");
  EXPECT_EQ(r.code, 2) << r.output;

  r = run("--map " + store + " -o " + out + " --colour red");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("unknown argument '--colour'"), std::string::npos) << r.output;

  r = run("--map " + store + " --publisher");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--publisher needs a value"), std::string::npos) << r.output;

  const std::string missing = path("no_such_map.gpkg");
  r = run("--map " + missing + " -o " + out);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find(missing), std::string::npos) << r.output;

  // A file that is not a GeoPackage at all.
  const std::string junk = path("junk.gpkg");
  std::ofstream(junk) << "this is not a GeoPackage\n";
  r = run("--map " + junk + " -o " + out);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find(junk), std::string::npos) << r.output;

  r = run("--map " + path("map.txt") + " -o " + out);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_FALSE(fs::exists(out));

  // The output folder does not exist: a write failure, the store is fine.
  r = run("--map " + store + " -o " + path("no/such/folder/feed.geojson"));
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("no/such/folder"), std::string::npos) << r.output;
}
