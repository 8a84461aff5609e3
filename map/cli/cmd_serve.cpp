// roadwork map serve: the WZDx feed and a web map of the store over HTTP, on loopback unless told.
//
//   GET /wzdx/v4.2/feed   the current sites as a WZDx 4.2 Work Zone Feed (built per request)
//   GET /                 the web map (index.html and /map.js, compiled in)
//   GET /api/sites        every site with its outline, state and counts (GeoJSON)
//   GET /api/sites/ID     one site's observations and passes
//   GET /api/tracks       the vehicles' tracks (GeoJSON)
//   GET /leaflet/FILE     Leaflet from --leaflet-dir (Debian's libjs-leaflet)
//
// Once listening it prints "serving http://HOST:PORT/" on stdout, so that a script started with
// --port 0 can read the port it got. SIGINT or SIGTERM stops it (exit 0).
// Exit status: 0 stopped by a signal; 1 the port could not be bound; 2 bad usage or a store
// location that cannot be opened as a map.
#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>

#include <roadwork/parse.h>

#include "map_cli.h"
#include "roadwork_map/site_json.h"
#include "roadwork_map/store.h"
#include "roadwork_map/wzdx.h"
#include "web_assets.h"

// Last: httplib.h brings in <resolv.h>, whose `_res` macro breaks Eigen (in the SDK's headers)
// when Eigen comes after it.
#include <httplib.h>

namespace roadwork::map::cli {

namespace {

namespace fs = std::filesystem;

constexpr const char* kDefaultLeafletDir = "/usr/share/javascript/leaflet";

void log_line(const std::string& text) {
  std::fprintf(stderr, "roadwork map serve: %s\n", text.c_str());
  std::fflush(stderr);
}

// The store, opened afresh for every request and closed after it. A store held open between
// requests would hold SQLite's read lock on a GeoPackage (GDAL keeps its statements), which
// blocks every `roadwork map ingest` at its commit; and each request then reads what the last
// commit left, from any process. Opening costs a few milliseconds. It is opened for reading
// (a GeoPackage read-only, without the writer lock), so a request never waits for an ingest's
// whole transaction, only, at worst, for SQLite to finish writing a commit.
class StoreOpener {
 public:
  explicit StoreOpener(std::string location) : location_(std::move(location)) {}

  template <typename Read>
  auto read(Read&& read_fn) const {
    auto store = open_store_for_reading(location_);
    return read_fn(*store);
  }

  const std::string& location() const { return location_; }

 private:
  std::string location_;
};

const char* content_type_of(const fs::path& file) {
  const std::string ext = file.extension().string();
  if (ext == ".js") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".png") return "image/png";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".map" || ext == ".json") return "application/json";
  return "application/octet-stream";
}

// A path below the Leaflet folder: plain names separated by '/', never "..", "." or empty parts.
bool safe_relative_path(const std::string& rel) {
  if (rel.empty() || rel.front() == '/' || rel.find('\\') != std::string::npos || rel.find('\0') != std::string::npos)
    return false;
  std::stringstream parts(rel);
  std::string part;
  while (std::getline(parts, part, '/'))
    if (part.empty() || part == "." || part == "..") return false;
  return rel.back() != '/';
}

bool read_file(const fs::path& path, std::string* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream text;
  text << in.rdbuf();
  *out = text.str();
  return static_cast<bool>(in) || in.eof();
}

void send_json(httplib::Response& res, const nlohmann::ordered_json& body, const char* type = "application/json") {
  res.set_header("Cache-Control", "no-store");  // the map changes with every ingested drive
  res.set_content(json_text(body), type);  // a name with invalid UTF-8 must not fail the answer
}

void send_error(httplib::Response& res, int status, const std::string& message) {
  res.status = status;
  res.set_header("Cache-Control", "no-store");
  res.set_content(message + "\n", "text/plain; charset=utf-8");
}

void send_asset(httplib::Response& res, const char* path) {
  const web::WebAsset* asset = web::find_web_asset(path);
  if (!asset) return send_error(res, 500, std::string("the page's ") + path + " was not compiled in");
  res.set_header("Cache-Control", "no-cache");
  res.set_content(reinterpret_cast<const char*>(asset->data), asset->size, asset->content_type);
}

// Runs `handle`; a store failure answers 500 with its message (and is logged), since the client
// can do nothing about it but report it.
template <typename Handle>
void answer(const httplib::Request& req, httplib::Response& res, Handle&& handle) {
  try {
    handle();
  } catch (const MapError& e) {
    log_line(req.method + " " + req.path + ": " + e.what());
    send_error(res, 500, e.what());
  } catch (const std::exception& e) {
    log_line(req.method + " " + req.path + ": " + e.what());
    send_error(res, 500, std::string("internal error: ") + e.what());
  }
}

void add_routes(httplib::Server& server, const StoreOpener& store, const WzdxOptions& feed_options,
                const fs::path& leaflet_dir) {
  server.Get("/", [](const httplib::Request&, httplib::Response& res) { send_asset(res, "index.html"); });
  server.Get("/index.html", [](const httplib::Request&, httplib::Response& res) { send_asset(res, "index.html"); });
  server.Get("/map.js", [](const httplib::Request&, httplib::Response& res) { send_asset(res, "map.js"); });

  server.Get("/wzdx/v4.2/feed", [&store, feed_options](const httplib::Request& req, httplib::Response& res) {
    answer(req, res, [&] {
      // Built from the store on every request, so the feed is as current as the map.
      const auto sites = store.read([](Store& s) { return s.all_sites(); });
      send_json(res, wzdx_feed(sites, feed_options), "application/geo+json");
    });
  });

  server.Get("/api/sites", [&store](const httplib::Request& req, httplib::Response& res) {
    answer(req, res, [&] { send_json(res, sites_geojson(store.read([](Store& s) { return s.all_sites(); }))); });
  });

  server.Get(R"(/api/sites/(\d{1,18}))", [&store](const httplib::Request& req, httplib::Response& res) {
    answer(req, res, [&] {
      long long id = 0;
      if (!parse_integer(req.matches[1], &id)) return send_error(res, 400, "bad site id " + std::string(req.matches[1]));
      std::optional<nlohmann::ordered_json> history = store.read([id](Store& s) -> std::optional<nlohmann::ordered_json> {
        // The store has no lookup by id; the site list is small next to its observations.
        for (const auto& site : s.all_sites())
          if (site.id == id) return site_history_json(site, s.observations(id), s.passes(id));
        return std::nullopt;
      });
      if (!history) return send_error(res, 404, "no site " + std::to_string(id) + " in " + store.location());
      send_json(res, *history);
    });
  });

  server.Get("/api/tracks", [&store](const httplib::Request& req, httplib::Response& res) {
    answer(req, res, [&] { send_json(res, tracks_geojson(store.read([](Store& s) { return s.tracks(); }))); });
  });

  server.Get(R"(/leaflet/(.+))", [leaflet_dir](const httplib::Request& req, httplib::Response& res) {
    const std::string rel = req.matches[1];
    if (!safe_relative_path(rel)) return send_error(res, 403, "refused path /leaflet/" + rel);
    const fs::path file = leaflet_dir / rel;
    std::error_code ec;
    std::string bytes;
    if (!fs::is_regular_file(file, ec) || !read_file(file, &bytes))
      return send_error(res, 404, "no file " + rel + " in the Leaflet folder " + leaflet_dir.string());
    res.set_header("Cache-Control", "max-age=3600");
    res.set_content(bytes, content_type_of(file));
  });

  server.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    // Only fill in a body the handlers left empty (httplib's own 404 and 400 answers).
    if (res.body.empty()) {
      res.set_content(std::to_string(res.status) + ": " + req.path +
                          (res.status == 404 ? " is not served here (try /, /wzdx/v4.2/feed, /api/sites)" : "") + "\n",
                      "text/plain; charset=utf-8");
    }
  });
}

}  // namespace

int cmd_serve(const Args& args) {
  if (wants_help(args)) {
    std::printf(
        "usage: roadwork map serve --map STORE [--bind ADDRESS] [--port N] [--leaflet-dir DIR]\n"
        "                          [feed options]\n"
        "\n"
        "Serves the map over HTTP: the WZDx 4.2 feed of the current sites at /wzdx/v4.2/feed, a web\n"
        "map at / (Leaflet, no tile server: outlines by state, history on click, tracks, scale bar;\n"
        "/#site=ID opens one site), and /api/sites, /api/sites/ID, /api/tracks as GeoJSON. Every\n"
        "answer is read from the store when asked, so it shows drives ingested meanwhile; an open\n"
        "page reads the sites and tracks again every 30 s.\n"
        "Prints \"serving http://ADDRESS:PORT/\" once listening; SIGINT or SIGTERM stops it.\n"
        "\n"
        "  --map STORE            the map (a .gpkg file or a PostGIS database), only read: a\n"
        "                         GeoPackage is opened read-only, without the writers' lock\n"
        "  --bind ADDRESS         the address to listen on (default 127.0.0.1: this machine only)\n"
        "  --port N               the TCP port (default 8080; 0 picks a free one)\n"
        "  --leaflet-dir DIR      Leaflet's leaflet.js, leaflet.css and images/ (default\n"
        "                         %s, Debian's libjs-leaflet)\n"
        "%s",
        kDefaultLeafletDir, wzdx_flags_help());
    return 0;
  }
  std::string location, bind = "127.0.0.1", port_text = "8080", leaflet_text;
  WzdxOptions feed_options;
  for (size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--map") {
      if (!take_value(args, &i, &location)) return 2;
    } else if (args[i] == "--bind") {
      if (!take_value(args, &i, &bind)) return 2;
    } else if (args[i] == "--port") {
      if (!take_value(args, &i, &port_text)) return 2;
    } else if (args[i] == "--leaflet-dir") {
      if (!take_value(args, &i, &leaflet_text)) return 2;
    } else {
      const int taken = take_wzdx_flag(args, &i, &feed_options);
      if (taken < 0) return 2;
      if (taken == 0) {
        std::fprintf(stderr, "roadwork map serve: unknown argument '%s' (see --help)\n", args[i].c_str());
        return 2;
      }
    }
  }
  if (location.empty()) {
    std::fprintf(stderr, "roadwork map serve: --map STORE is required\n");
    return 2;
  }
  long long port = 0;
  if (!parse_integer(port_text, &port) || port < 0 || port > 65535) {
    std::fprintf(stderr, "roadwork map serve: --port expects 0 to 65535, got '%s'\n", port_text.c_str());
    return 2;
  }
  const std::string problem = wzdx_options_problem(feed_options);
  if (!problem.empty()) {
    std::fprintf(stderr, "roadwork map serve: %s\n", problem.c_str());
    return 2;
  }
  const fs::path leaflet_dir = leaflet_text.empty() ? fs::path(kDefaultLeafletDir) : fs::path(leaflet_text);
  std::error_code ec;
  if (!fs::is_regular_file(leaflet_dir / "leaflet.js", ec)) {
    const std::string why = leaflet_dir.string() + " has no leaflet.js";
    // A folder asked for must be right; without the default one the feed and API still work.
    if (!leaflet_text.empty()) {
      std::fprintf(stderr, "roadwork map serve: --leaflet-dir %s\n", why.c_str());
      return 2;
    }
    log_line("warning: " + why + " (install libjs-leaflet): the page will show no map");
  }

  const StoreOpener store(location);
  std::string description;
  try {
    // Fail now, not at the first request, when the map is not there.
    description = store.read([](Store& s) { return s.describe(); });
  } catch (const MapError& e) {
    std::fprintf(stderr, "roadwork map serve: %s\n", e.what());
    return store_open_failure_code(location);
  }

  // The signals go to one thread that stops the server; every other thread has them blocked,
  // so neither httplib's workers nor a store call is ever interrupted.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  ::signal(SIGPIPE, SIG_IGN);  // a client that hangs up must not end the server

  httplib::Server server;
  add_routes(server, store, feed_options, leaflet_dir);

  int bound = -1;
  if (port == 0)
    bound = server.bind_to_any_port(bind);
  else if (server.bind_to_port(bind, static_cast<int>(port)))
    bound = static_cast<int>(port);
  if (bound < 0) {
    std::fprintf(stderr, "roadwork map serve: cannot listen on %s:%lld (address in use or not this machine's)\n",
                 bind.c_str(), port);
    return 1;
  }

  std::atomic<bool> signalled{false}, finished{false};
  std::thread signal_thread([&] {
    int sig = 0;
    sigwait(&stop_signals, &sig);
    if (finished) return;
    signalled = true;
    // httplib ignores a stop() that comes before listen_after_bind() has started: repeat it
    // until the server has ended.
    while (!finished) {
      server.stop();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });

  std::printf("serving http://%s:%d/\n", bind.c_str(), bound);
  std::fflush(stdout);
  log_line("map " + description + ", Leaflet from " + leaflet_dir.string());
  if (bind != "127.0.0.1" && bind != "::1" && bind != "localhost")
    log_line("note: listening on " + bind + ", so other machines can read the map (no authentication)");
  const bool listened = server.listen_after_bind();
  finished = true;

  // The server ended without a signal (it failed): wake the signal thread so it can be joined.
  if (!signalled) pthread_kill(signal_thread.native_handle(), SIGTERM);
  signal_thread.join();
  if (!listened && !signalled) {
    std::fprintf(stderr, "roadwork map serve: the server on %s:%d stopped unexpectedly\n", bind.c_str(), bound);
    return 1;
  }
  log_line("stopped");
  return 0;
}

}  // namespace roadwork::map::cli
