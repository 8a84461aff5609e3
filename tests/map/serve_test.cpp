// `roadwork map serve` end to end: a GeoPackage map with sites in every state, observations from
// two vehicles, a pass and tracks; the server started as a child on a free loopback port; the
// feed and the API read over HTTP; then the page driven in headless Chromium, once for its DOM
// (summary, one outline per site, the deep-linked site's popup with its history, the scale bar),
// once past its 30 s refresh (drawn anew, popup and view kept) and once for a screenshot, kept as
// tests/artefacts/map_serve.png. Every wait is bounded.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <roadwork/output_file.h>

#include "roadwork_map/geometry.h"
#include "roadwork_map/store.h"
#include "roadwork_map/wzdx.h"

// Last: httplib.h brings in <resolv.h>, whose `_res` macro breaks Eigen when Eigen comes after it.
#include <httplib.h>

namespace fs = std::filesystem;
using nlohmann::json;
using namespace roadwork::map;

namespace {

const std::string kMapCli = ROADWORK_BINARY_DIR "/bin/roadwork-map";
const std::string kFeedDir = ROADWORK_BINARY_DIR "/tests/map_feeds";
const std::string kArtefactDir = ROADWORK_BINARY_DIR "/tests/artefacts";
const std::string kChromium = "/usr/bin/chromium";
const LonLat kOrigin{13.2905, 52.4503};
constexpr int kWaitS = 30;  // for the server's first line, its exit, and each Chromium run

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

size_t count_of(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

UtcMicros utc(const char* text) {
  UtcMicros t = 0;
  EXPECT_TRUE(parse_utc(text, &t)) << text;
  return t;
}

// A site along a road running east from the origin, `east` m in.
Site site_at(SiteState state, double east, double length, double north = 2.0) {
  const MetricFrame frame(kOrigin);
  auto at = [&](double x, double y) { return frame.to_lonlat(roadwork::Vec2(east + x, y)); };
  Site s;
  s.state = state;
  s.outline = {at(0, north), at(length, north), at(length, north + 3), at(0, north + 3)};
  s.start = at(0, north);
  s.end = at(length, north);
  s.far_corner = at(length, north + 3);
  s.length_m = length;
  s.depth_m = 3.0;
  s.objects = {{1, 9, 1, 0}};
  return s;
}

Report report_of(const Site& s, const std::string& vehicle, const std::string& drive, const char* first,
                 const char* last, std::int64_t roadwork_id) {
  Report r;
  r.vehicle = vehicle;
  r.drive = drive;
  r.roadwork_id = roadwork_id;
  r.first_seen = utc(first);
  r.last_seen = utc(last);
  r.outline = s.outline;
  r.start = s.start;
  r.end = s.end;
  r.far_corner = s.far_corner;
  r.length_m = s.length_m;
  r.depth_m = s.depth_m;
  r.objects = s.objects;
  r.source = vehicle + "/roadworks.geojson#roadwork-" + std::to_string(roadwork_id);
  return r;
}

// The map the server shows: four sites in four states, along 400 m of road.
struct TestMap {
  std::int64_t new_id = 0, confirmed_id = 0, changed_id = 0, gone_id = 0;
};

TestMap populate(Store& store) {
  TestMap ids;
  const MetricFrame frame(kOrigin);
  BBox area = bbox_of({kOrigin, frame.to_lonlat(roadwork::Vec2(500, 50))});
  WriteTransaction tx(store, expand(area, 100));

  Site confirmed = site_at(SiteState::kConfirmed, 40, 60);
  confirmed.first_seen = utc("2026-12-01T09:10:00Z");
  confirmed.last_seen = utc("2026-12-20T15:31:40Z");
  confirmed.observation_count = 2;
  confirmed.drive_count = 2;
  confirmed.last_vehicle = "van-2";
  ids.confirmed_id = store.insert_site(confirmed);
  store.insert_observation(ids.confirmed_id,
                           report_of(confirmed, "car-1", "2026-12-01T09:00:00Z", "2026-12-01T09:10:00Z", "2026-12-01T09:10:09Z", 1));
  store.insert_observation(ids.confirmed_id,
                           report_of(confirmed, "van-2", "2026-12-20T15:20:00Z", "2026-12-20T15:31:30Z", "2026-12-20T15:31:40Z", 4));

  Site fresh = site_at(SiteState::kNew, 150, 25, -6.0);
  fresh.first_seen = utc("2026-12-20T15:32:05Z");
  fresh.last_seen = utc("2026-12-20T15:32:12Z");
  fresh.observation_count = 1;
  fresh.drive_count = 1;
  fresh.last_vehicle = "van-2";
  ids.new_id = store.insert_site(fresh);
  store.insert_observation(ids.new_id,
                           report_of(fresh, "van-2", "2026-12-20T15:20:00Z", "2026-12-20T15:32:05Z", "2026-12-20T15:32:12Z", 5));

  Site changed = site_at(SiteState::kChanged, 230, 80);
  changed.first_seen = utc("2026-12-01T09:11:00Z");
  changed.last_seen = utc("2026-12-20T15:33:00Z");
  changed.observation_count = 2;
  changed.drive_count = 2;
  changed.last_vehicle = "van-2";
  ids.changed_id = store.insert_site(changed);
  store.insert_observation(ids.changed_id,
                           report_of(site_at(SiteState::kNew, 230, 50), "car-1", "2026-12-01T09:00:00Z",
                                     "2026-12-01T09:11:00Z", "2026-12-01T09:11:06Z", 2));
  store.insert_observation(ids.changed_id,
                           report_of(changed, "van-2", "2026-12-20T15:20:00Z", "2026-12-20T15:32:50Z", "2026-12-20T15:33:00Z", 6));

  Site gone = site_at(SiteState::kGone, 360, 30);
  gone.first_seen = utc("2026-12-01T09:12:00Z");
  gone.last_seen = utc("2026-12-01T09:12:05Z");
  gone.gone_since = utc("2026-12-20T15:33:40Z");
  gone.observation_count = 1;
  gone.drive_count = 1;
  gone.last_vehicle = "car-1";
  ids.gone_id = store.insert_site(gone);
  store.insert_observation(ids.gone_id,
                           report_of(gone, "car-1", "2026-12-01T09:00:00Z", "2026-12-01T09:12:00Z", "2026-12-01T09:12:05Z", 3));
  store.insert_pass(Pass{ids.gone_id, "van-2", "2026-12-20T15:20:00Z", utc("2026-12-20T15:33:40Z")});

  // Both drives went east along the road, the van a little further.
  for (const auto& [vehicle, drive, start, length] :
       {std::tuple<const char*, const char*, const char*, double>{"car-1", "2026-12-01T09:00:00Z", "2026-12-01T09:09:50Z", 420},
        {"van-2", "2026-12-20T15:20:00Z", "2026-12-20T15:31:20Z", 460}}) {
    Track t;
    t.vehicle = vehicle;
    t.drive = drive;
    const UtcMicros t0 = utc(start);
    for (double x = -20; x <= length; x += 10) {
      t.points.push_back(frame.to_lonlat(roadwork::Vec2(x, 0.0)));
      t.times.push_back(t0 + static_cast<UtcMicros>((x + 20) / 12.0 * kMicrosPerSecond));
    }
    store.put_track(t);
  }
  tx.commit();
  return ids;
}

// The server as a child process: its first stdout line tells the port.
class ServerProcess {
 public:
  ~ServerProcess() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (stdout_fd_ >= 0) ::close(stdout_fd_);
  }

  // Starts it and waits for "serving http://127.0.0.1:PORT/". Empty when it worked, else why not.
  std::string start(const std::vector<std::string>& args, const std::string& log_path) {
    int out[2];
    if (::pipe(out) != 0) return "pipe failed";
    pid_ = ::fork();
    if (pid_ < 0) return "fork failed";
    if (pid_ == 0) {
      ::dup2(out[1], STDOUT_FILENO);
      const int log = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (log >= 0) ::dup2(log, STDERR_FILENO);
      ::close(out[0]);
      ::close(out[1]);
      std::vector<char*> argv;
      argv.push_back(const_cast<char*>(kMapCli.c_str()));
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(kMapCli.c_str(), argv.data());
      ::_exit(127);
    }
    ::close(out[1]);
    stdout_fd_ = out[0];
    std::string line;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(kWaitS);
    while (line.find('\n') == std::string::npos) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return "the server printed no line within " + std::to_string(kWaitS) + " s";
      pollfd p{stdout_fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      char buf[256];
      const ssize_t n = ::read(stdout_fd_, buf, sizeof buf);
      if (n <= 0) return "the server exited before listening: " + slurp(log_path);
      line.append(buf, static_cast<size_t>(n));
    }
    std::smatch m;
    static const std::regex kServing(R"(^serving http://127\.0\.0\.1:(\d+)/\n)");
    if (!std::regex_search(line, m, kServing)) return "unexpected first line: " + line;
    port_ = std::stoi(m[1]);
    return {};
  }

  int port() const { return port_; }

  // Sends `sig` and waits (bounded) for the exit; the exit status, or -1 (killed by a signal),
  // or -2 (still running after the wait, then killed).
  int stop(int sig) {
    ::kill(pid_, sig);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(kWaitS);
    int status = 0;
    while (std::chrono::steady_clock::now() < deadline) {
      const pid_t r = ::waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return -2;
  }

 private:
  pid_t pid_ = -1;
  int stdout_fd_ = -1;
  int port_ = 0;
};

struct ChromiumRun {
  int code = -1;
  std::string stdout_text;
};

// One headless Chromium run with a fresh profile, bounded by kWaitS real seconds; the page gets
// `virtual_ms` of virtual time (its timers run that far ahead, without waiting in real time).
ChromiumRun run_chromium(const std::string& url, const std::string& extra, const fs::path& work, const std::string& name,
                         int virtual_ms = 10000) {
  const fs::path profile = work / ("profile-" + name);
  fs::remove_all(profile);
  fs::create_directories(profile);
  const std::string out = (work / (name + ".out")).string();
  const std::string cmd = "timeout -k 5 " + std::to_string(kWaitS) + " " + kChromium +
                          " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
                          " --disable-background-networking --disable-component-update --disable-sync"
                          " --user-data-dir=" + profile.string() + " --virtual-time-budget=" + std::to_string(virtual_ms) + " " + extra + " '" + url +
                          "' > " + out + " 2> " + (work / (name + ".stderr")).string();
  const int rc = std::system(cmd.c_str());
  ChromiumRun r;
  r.code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  r.stdout_text = slurp(out);
  fs::remove_all(profile);
  return r;
}

// The SVG path data ("M...z") of site `id`'s outline in a DOM dump; empty when it is not there.
std::string outline_path_of(const std::string& html, std::int64_t id) {
  const std::regex path("<path class=\"site-outline[^\"]* site-" + std::to_string(id) + " [^>]* d=\"([^\"]+)\"");
  std::smatch m;
  return std::regex_search(html, m, path) ? m[1].str() : std::string();
}

// The map pane's offset ("translate3d(170px, 97px, 0px)") in a DOM dump: with the outlines'
// path data, where the map is on the screen. Empty when it is not there.
std::string map_pane_offset(const std::string& html) {
  static const std::regex pane(R"(<div class="leaflet-pane leaflet-map-pane[^"]*" style="transform: ([^;"]+);)");
  std::smatch m;
  return std::regex_search(html, m, pane) ? m[1].str() : std::string();
}

// Pixels within `tol` of an sRGB colour (#rrggbb) in a BGR image.
int pixels_near(const cv::Mat& bgr, unsigned rgb, int tol) {
  const int r = (rgb >> 16) & 0xFF, g = (rgb >> 8) & 0xFF, b = rgb & 0xFF;
  int n = 0;
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b& p = bgr.at<cv::Vec3b>(y, x);
      if (std::abs(p[2] - r) <= tol && std::abs(p[1] - g) <= tol && std::abs(p[0] - b) <= tol) ++n;
    }
  return n;
}

}  // namespace

TEST(MapServe, ServesTheFeedTheApiAndAPageThatShowsTheSites) {
  ASSERT_TRUE(fs::exists(kMapCli)) << kMapCli << " is not built";
  ASSERT_TRUE(fs::exists(kChromium)) << kChromium << " is missing (Debian package chromium)";
  ASSERT_TRUE(fs::exists("/usr/share/javascript/leaflet/leaflet.js")) << "Debian package libjs-leaflet is missing";

  const fs::path work = fs::path(ROADWORK_BINARY_DIR) / "tests" / "map_serve";
  fs::remove_all(work);
  fs::create_directories(work);
  fs::create_directories(kFeedDir);
  fs::create_directories(kArtefactDir);
  const std::string store_path = (work / "map.gpkg").string();
  TestMap ids;
  {
    auto store = open_geopackage(store_path, true);
    ids = populate(*store);
  }

  ServerProcess server;
  // The map's dates are fixed, so its sites go stale with time: --include-stale keeps the feed
  // the same whenever the test runs (feed_test checks that stale sites are left out by default).
  const std::string started = server.start(
      {"serve", "--map", store_path, "--port", "0", "--publisher", "Test City", "--include-stale"},
      (work / "server.log").string());
  ASSERT_EQ(started, "") << started;
  ASSERT_GT(server.port(), 0);

  httplib::Client http("127.0.0.1", server.port());
  http.set_connection_timeout(kWaitS, 0);
  http.set_read_timeout(kWaitS, 0);

  // The feed: the three current sites, with the publisher given on the command line.
  auto res = http.Get("/wzdx/v4.2/feed");
  ASSERT_TRUE(res) << "no answer from /wzdx/v4.2/feed: " << httplib::to_string(res.error());
  ASSERT_EQ(res->status, 200) << res->body;
  EXPECT_EQ(res->get_header_value("Content-Type"), "application/geo+json");
  ASSERT_TRUE(roadwork::write_file_atomically(kFeedDir + "/serve.geojson", res->body).is_ok());
  json feed = json::parse(res->body);
  EXPECT_EQ(feed["feed_info"]["publisher"], "Test City");
  ASSERT_EQ(feed["features"].size(), 3u);
  std::vector<std::string> event_ids;
  for (const auto& f : feed["features"]) event_ids.push_back(f["id"]);
  EXPECT_EQ(event_ids, (std::vector<std::string>{wzdx_event_id("roadwork-fleet-map", ids.confirmed_id),
                                                 wzdx_event_id("roadwork-fleet-map", ids.new_id),
                                                 wzdx_event_id("roadwork-fleet-map", ids.changed_id)}));

  // The sites, gone included, and one site's history.
  res = http.Get("/api/sites");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200);
  const json sites = json::parse(res->body);
  ASSERT_EQ(sites["features"].size(), 4u);
  EXPECT_EQ(sites["features"][3]["properties"]["state"], "gone");
  EXPECT_EQ(sites["features"][3]["properties"]["gone_since"], "2026-12-20T15:33:40Z");

  res = http.Get(("/api/sites/" + std::to_string(ids.gone_id)).c_str());
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  const json gone = json::parse(res->body);
  ASSERT_EQ(gone["passes"].size(), 1u);
  EXPECT_EQ(gone["passes"][0]["vehicle"], "van-2");
  ASSERT_EQ(gone["observations"].size(), 1u);
  EXPECT_EQ(gone["observations"][0]["vehicle"], "car-1");

  res = http.Get("/api/sites/987654");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 404);
  EXPECT_NE(res->body.find("no site 987654"), std::string::npos) << res->body;

  res = http.Get("/api/tracks");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200);
  EXPECT_EQ(json::parse(res->body)["features"].size(), 2u);

  // The page and Leaflet; nothing outside the Leaflet folder.
  res = http.Get("/");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_NE(res->body.find("/leaflet/leaflet.js"), std::string::npos);
  res = http.Get("/leaflet/leaflet.js");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_GT(res->body.size(), 100000u);
  res = http.Get("/leaflet/images/%2e%2e/%2e%2e/leaflet/leaflet.js");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 403) << res->body;
  res = http.Get("/no/such/page");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 404);

  // The feed is built per request: a site added while the server runs is in the next one. Its
  // vehicle's name is not UTF-8 (a Latin-1 byte), which must not fail the answers.
  {
    auto store = open_geopackage(store_path, false);
    Site late = site_at(SiteState::kNew, 480, 12);
    late.first_seen = late.last_seen = utc("2026-12-21T07:00:00Z");
    late.observation_count = late.drive_count = 1;
    late.last_vehicle = "van-\xff";
    WriteTransaction tx(*store, expand(bbox_of(late.outline), 10));
    store->insert_site(late);
    tx.commit();
  }
  res = http.Get("/wzdx/v4.2/feed");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  feed = json::parse(res->body);
  ASSERT_EQ(feed["features"].size(), 4u);
  const std::string late_description = feed["features"][3]["properties"]["core_details"]["description"];
  EXPECT_NE(late_description.find("by van-\xEF\xBF\xBD."), std::string::npos) << late_description;
  res = http.Get("/api/sites");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  EXPECT_EQ(json::parse(res->body)["features"][4]["properties"]["last_vehicle"], "van-\xEF\xBF\xBD");

  // The page in a browser, opened on the confirmed site's deep link.
  const std::string url = "http://127.0.0.1:" + std::to_string(server.port()) + "/#site=" + std::to_string(ids.confirmed_id);
  // The screenshot's window size: there the popup fits beside the sites without Leaflet's
  // animated pan, so the view is settled when the DOM is dumped (compared after a refresh below).
  const std::string window = " --window-size=1200,800";
  const ChromiumRun dom = run_chromium(url, "--dump-dom" + window, work, "dom");
  ASSERT_NE(dom.code, 124) << "Chromium did not finish within " << kWaitS << " s (see " << work << "/dom.stderr)";
  ASSERT_EQ(dom.code, 0) << "Chromium failed (see " << work << "/dom.stderr)";
  const std::string& html = dom.stdout_text;
  ASSERT_NE(html.find("data-ready=\"1\""), std::string::npos) << "the page did not finish loading:\n" << html;
  EXPECT_NE(html.find("<p id=\"summary\">5 sites: 2 new, 1 confirmed, 1 changed, 1 gone</p>"), std::string::npos) << html;
  EXPECT_NE(html.find("2 vehicle tracks"), std::string::npos);
  // One outline per site, drawn as an SVG path with its state in the class.
  EXPECT_EQ(count_of(html, "<path class=\"site-outline"), 5u) << html;
  EXPECT_EQ(count_of(html, "site-outline site-state-gone"), 1u);
  EXPECT_EQ(count_of(html, "site-outline site-state-new"), 2u);
  EXPECT_EQ(count_of(html, "<path class=\"vehicle-track"), 2u);
  EXPECT_EQ(count_of(html, "class=\"site-item"), 5u);
  EXPECT_NE(html.find("leaflet-control-scale-line"), std::string::npos) << "no scale bar";
  EXPECT_NE(html.find("id=\"legend\""), std::string::npos) << "no legend";
  // The deep-linked site's popup, with both observations and who made them.
  const std::string popup_id = "id=\"site-popup-" + std::to_string(ids.confirmed_id) + "\"";
  const size_t popup = html.find(popup_id);
  ASSERT_NE(popup, std::string::npos) << "no popup for site " << ids.confirmed_id << ":\n" << html;
  const std::string popup_html = html.substr(popup, html.find("</div>", popup) - popup);
  EXPECT_EQ(count_of(popup_html, "<tr class=\"observation\">"), 2u) << popup_html;
  EXPECT_NE(popup_html.find("<td class=\"vehicle\">car-1</td><td class=\"drive\">2026-12-01T09:00:00Z</td>"),
            std::string::npos) << popup_html;
  EXPECT_NE(popup_html.find("<td class=\"vehicle\">van-2</td>"), std::string::npos) << popup_html;
  EXPECT_NE(popup_html.find("<span class=\"first-seen\">2026-12-20T15:31:30Z</span> (10 s)"), std::string::npos)
      << popup_html;
  EXPECT_NE(popup_html.find(">confirmed<"), std::string::npos) << popup_html;
  EXPECT_NE(popup_html.find("2 observations on 2 drives"), std::string::npos) << popup_html;
  EXPECT_EQ(html.find("data-refreshes"), std::string::npos) << "refreshed within 10 s of virtual time";

  // 40 s of virtual time: the page has read the sites and tracks again (every 30 s) and drawn
  // them anew, each once (the old layers gone), the popup still open with its history, and the
  // view where it was (an outline in the same place on the screen).
  const ChromiumRun later = run_chromium(url, "--dump-dom" + window, work, "refresh", 40000);
  ASSERT_EQ(later.code, 0) << "Chromium failed (see " << work << "/refresh.stderr)";
  const std::string& refreshed = later.stdout_text;
  EXPECT_NE(refreshed.find("data-refreshes=\"1\""), std::string::npos) << "no refresh in 40 s:\n" << refreshed;
  EXPECT_EQ(count_of(refreshed, "<path class=\"site-outline"), 5u) << refreshed;
  EXPECT_EQ(count_of(refreshed, "<path class=\"vehicle-track"), 2u);
  EXPECT_EQ(count_of(refreshed, "class=\"site-item"), 5u);
  EXPECT_NE(refreshed.find(popup_id), std::string::npos) << "the popup closed on refresh:\n" << refreshed;
  EXPECT_FALSE(outline_path_of(html, ids.confirmed_id).empty()) << html;
  EXPECT_FALSE(map_pane_offset(html).empty()) << html;
  EXPECT_EQ(map_pane_offset(refreshed), map_pane_offset(html));
  EXPECT_EQ(outline_path_of(refreshed, ids.confirmed_id), outline_path_of(html, ids.confirmed_id));
  EXPECT_EQ(outline_path_of(refreshed, ids.gone_id), outline_path_of(html, ids.gone_id));

  // The screenshot kept as the artefact: the deep-linked page, popup open.
  const std::string png = kArtefactDir + "/map_serve.png";
  fs::remove(png);
  const ChromiumRun shot = run_chromium(url, "--screenshot=" + png + " --window-size=1200,800", work, "screenshot");
  ASSERT_NE(shot.code, 124) << "Chromium did not finish the screenshot within " << kWaitS << " s";
  ASSERT_EQ(shot.code, 0) << "Chromium failed (see " << work << "/screenshot.stderr)";
  ASSERT_TRUE(fs::exists(png)) << "no screenshot written";
  EXPECT_EQ(slurp(png).substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  const cv::Mat image = cv::imread(png, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty()) << png << " is not a readable PNG";
  EXPECT_EQ(image.cols, 1200);
  EXPECT_EQ(image.rows, 800);

  // The map without a popup: every state's outline must show in it. Only the map's own area
  // counts, not the side list (260 px on the right) nor the legend (bottom left), whose swatches
  // have the same colours.
  const std::string plain_png = kArtefactDir + "/map_serve_sites.png";
  fs::remove(plain_png);
  const std::string plain_url = "http://127.0.0.1:" + std::to_string(server.port()) + "/";
  const ChromiumRun plain = run_chromium(plain_url, "--screenshot=" + plain_png + " --window-size=1200,800", work, "plain");
  ASSERT_EQ(plain.code, 0) << "Chromium failed (see " << work << "/plain.stderr)";
  cv::Mat map_area = cv::imread(plain_png, cv::IMREAD_COLOR);
  ASSERT_EQ(map_area.cols, 1200) << plain_png;
  map_area = map_area(cv::Rect(0, 0, 1200 - 260, 800)).clone();
  map_area(cv::Rect(0, 800 - 160, 240, 160)).setTo(cv::Scalar(255, 255, 255));
  for (const auto& [state, colour] : {std::pair<const char*, unsigned>{"new", 0x1f6fd1}, {"confirmed", 0x1e9e3a},
                                      {"changed", 0xe8790c}, {"gone", 0x808080}})
    EXPECT_GT(pixels_near(map_area, colour, 12), 30) << "no " << state << " outline in " << plain_png;

  EXPECT_EQ(server.stop(SIGTERM), 0) << slurp((work / "server.log").string());
}

TEST(MapServe, BadUsageAndAMissingStoreExitTwo) {
  const fs::path work = fs::path(ROADWORK_BINARY_DIR) / "tests" / "map_serve_usage";
  fs::remove_all(work);
  fs::create_directories(work);
  auto run = [&](const std::string& args) {
    const std::string log = (work / "log.txt").string();
    const int rc = std::system(("timeout 20 " + kMapCli + " serve " + args + " > " + log + " 2>&1").c_str());
    return std::make_pair(WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, slurp(log));
  };
  auto [code, text] = run("--port 0");
  EXPECT_EQ(code, 2) << text;
  EXPECT_NE(text.find("--map STORE is required"), std::string::npos) << text;

  std::tie(code, text) = run("--map " + (work / "missing.gpkg").string() + " --port 0");
  EXPECT_EQ(code, 2) << text;
  EXPECT_NE(text.find((work / "missing.gpkg").string()), std::string::npos) << text;

  std::tie(code, text) = run("--map x.gpkg --port 70000");
  EXPECT_EQ(code, 2) << text;
  EXPECT_NE(text.find("--port expects 0 to 65535"), std::string::npos) << text;

  std::tie(code, text) = run("--map x.gpkg --leaflet-dir " + work.string());
  EXPECT_EQ(code, 2) << text;
  EXPECT_NE(text.find("has no leaflet.js"), std::string::npos) << text;
}
