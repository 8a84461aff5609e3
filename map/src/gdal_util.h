// GDAL set up once per process for the map library: drivers registered, errors collected
// quietly (the library reports them in its own MapError messages instead of on stderr).
#pragma once

#include <string>

namespace roadwork::map {

void ensure_gdal();
// The last GDAL/OGR error message of this thread, or "unknown GDAL error".
std::string gdal_error();

}  // namespace roadwork::map
