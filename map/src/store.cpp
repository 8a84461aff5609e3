#include "roadwork_map/store.h"

#include <mutex>

#include <cpl_error.h>
#include <gdal.h>

#include "gdal_util.h"

namespace roadwork::map {

void ensure_gdal() {
  static std::once_flag once;
  std::call_once(once, [] {
    GDALAllRegister();
    CPLSetErrorHandler(CPLQuietErrorHandler);
  });
}

std::string gdal_error() {
  const char* m = CPLGetLastErrorMsg();
  if (!m || !*m) return "unknown GDAL error";
  std::string msg = m;
  // SQLite errors come wrapped in the whole failed statement; the cause is what follows it.
  const auto cut = msg.rfind(" failed: ");
  if (msg.size() > 160 && cut != std::string::npos) msg = msg.substr(cut + 9);
  return msg;
}

namespace {
// Debian's GDAL prints its errors on stderr by default; they are reported in MapError instead.
// (The handler is process-wide: a process that links this library hears GDAL through it.)
bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }
bool ends_with(const std::string& s, const char* suffix) {
  const std::string x(suffix);
  return s.size() >= x.size() && s.compare(s.size() - x.size(), x.size(), x) == 0;
}
}  // namespace

bool is_database_location(const std::string& location) {
  return starts_with(location, "postgresql://") || starts_with(location, "postgres://") ||
         starts_with(location, "postgres:");
}

namespace {
std::string conninfo_of(const std::string& location) {
  return starts_with(location, "postgres:") && !starts_with(location, "postgres://") ? location.substr(9) : location;
}
}  // namespace

std::unique_ptr<Store> open_store_for_reading(const std::string& location) {
  if (is_database_location(location)) return open_postgis(conninfo_of(location), false);
  if (ends_with(location, ".gpkg") || ends_with(location, ".GPKG")) return open_geopackage(location, false, true);
  return open_store(location, false);  // the error naming what is expected
}

std::unique_ptr<Store> open_store(const std::string& location, bool create) {
  if (is_database_location(location)) return open_postgis(conninfo_of(location), create);
  if (ends_with(location, ".gpkg") || ends_with(location, ".GPKG")) return open_geopackage(location, create);
  throw MapError("map store '" + location +
                 "': expected a GeoPackage file (*.gpkg), a postgresql:// URI or postgres:KEY=VALUE ...");
}

}  // namespace roadwork::map
