// Where the map lives: one interface, two stores.
//
// - GeoPackage through GDAL (`map.gpkg`, the embedded default): one file that QGIS opens, with
//   layers `sites`, `observations`, `passes` and `tracks`, each with GDAL's R-tree index.
// - PostgreSQL + PostGIS (`postgresql://...` or `postgres:KEY=VALUE ...`), for a fleet: the same
//   tables with GiST indexes.
//
// Writes happen only between begin_write() and commit(). begin_write takes the store's write
// lock for an area (GeoPackage: the whole file, a lock file beside it; PostGIS: advisory locks
// on the 0.01° grid cells the area touches, so writers in different places run in parallel) and
// starts a transaction; rollback(), or destroying the store, undoes everything since. Readers
// never see half a drive; a store opened for reading (open_store_for_reading) takes no writer
// lock, so it never waits behind a writer's lock (SQLite may still let it wait for a commit
// being written, at most its busy timeout).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "roadwork_map/model.h"

namespace roadwork::map {

class Store {
 public:
  virtual ~Store() = default;

  // "GeoPackage out/map.gpkg", "PostGIS dbname=roadwork host=/tmp/pg": for messages.
  virtual std::string describe() const = 0;

  virtual void begin_write(const BBox& area) = 0;
  virtual void commit() = 0;
  virtual void rollback() = 0;

  // Sites whose outline's bounding box intersects `area` (through the spatial index).
  virtual std::vector<Site> sites_in(const BBox& area) = 0;
  virtual std::vector<Site> all_sites() = 0;
  virtual std::size_t site_count() = 0;
  // Returns the new id.
  virtual std::int64_t insert_site(const Site& s) = 0;
  virtual void update_site(const Site& s) = 0;

  // Whether this exact report (vehicle, drive, roadwork id) is stored already: ingesting the
  // same drive twice adds nothing.
  virtual bool has_observation(const std::string& vehicle, const std::string& drive,
                               std::int64_t roadwork_id) = 0;
  virtual std::int64_t insert_observation(std::int64_t site_id, const Report& r) = 0;
  virtual std::vector<Observation> observations(std::int64_t site_id) = 0;
  virtual std::size_t observation_count() = 0;

  virtual void insert_pass(const Pass& p) = 0;
  virtual std::vector<Pass> passes(std::int64_t site_id) = 0;

  // One track per (vehicle, drive); a second put replaces it.
  virtual void put_track(const Track& t) = 0;
  virtual std::vector<Track> tracks() = 0;
};

// Opens (creating it where `create`) the store at `location`:
//   *.gpkg                                  GeoPackage
//   postgresql://... | postgres://...       PostGIS, a libpq URI
//   postgres:KEY=VALUE ...                  PostGIS, libpq keywords ("postgres:dbname=map host=/tmp/pg")
// Anything else, a file that is not a GeoPackage or lacks the map's layers, a database that
// cannot be reached or lacks PostGIS: MapError naming the location and the cause.
std::unique_ptr<Store> open_store(const std::string& location, bool create);
// The same for readers (feeds, the server, diffs): it must exist; a GeoPackage is opened
// read-only, so begin_write fails.
std::unique_ptr<Store> open_store_for_reading(const std::string& location);
// Whether `location` names a PostGIS database rather than a GeoPackage file.
bool is_database_location(const std::string& location);

// The two implementations, for tests that want one in particular.
std::unique_ptr<Store> open_geopackage(const std::string& path, bool create, bool read_only = false);
std::unique_ptr<Store> open_postgis(const std::string& conninfo, bool create);

// Ends a write transaction on scope exit: rollback unless commit() was called.
class WriteTransaction {
 public:
  WriteTransaction(Store& s, const BBox& area) : store_(s) { store_.begin_write(area); }
  ~WriteTransaction() {
    if (!done_) {
      try {
        store_.rollback();
      } catch (...) {
      }
    }
  }
  void commit() {
    store_.commit();
    done_ = true;
  }
  WriteTransaction(const WriteTransaction&) = delete;
  WriteTransaction& operator=(const WriteTransaction&) = delete;

 private:
  Store& store_;
  bool done_ = false;
};

}  // namespace roadwork::map
