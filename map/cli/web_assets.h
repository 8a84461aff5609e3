// The web map's files (map/web/), compiled into roadwork-map by map/web/embed_assets.cmake so that
// `roadwork map serve` needs no share folder beside an installed binary.
#pragma once

#include <cstddef>
#include <string_view>

namespace roadwork::map::web {

struct WebAsset {
  const char* path;          // as under map/web: "index.html", "map.js"
  const char* content_type;  // "text/html; charset=utf-8", ...
  const unsigned char* data;
  std::size_t size;
};

// Every embedded file (defined in the generated web_assets.cpp).
extern const WebAsset kWebAssets[];
extern const std::size_t kWebAssetCount;

inline const WebAsset* find_web_asset(std::string_view path) {
  for (std::size_t i = 0; i < kWebAssetCount; ++i)
    if (path == kWebAssets[i].path) return &kWebAssets[i];
  return nullptr;
}

}  // namespace roadwork::map::web
