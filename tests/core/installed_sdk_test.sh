#!/usr/bin/env bash
# The SDK as a third party sees it (docs/plugin-guide.md, step by step): roadwork installed into
# a temporary prefix; the out-of-tree example plugin configured against it with only the
# components it uses, built, unit-tested and installed into a prefix of its own; `roadwork`
# pointed at that prefix by a plugin-path file; a copy of a shipped graph with the guide's
# recorder node added, run by the installed `roadwork` from a folder of its own.
set -euo pipefail
src=$1 build=$2 cmake=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
step() { echo "-- $*"; }
fail() { echo "FAILED: $*"; exit 1; }

step "install roadwork into $tmp/prefix"
"$cmake" --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log"

step "configure the example against the installed SDK, without OpenCV or GeographicLib"
"$cmake" -S "$src/examples/out_of_tree_plugin" -B "$tmp/build" -DCMAKE_PREFIX_PATH="$tmp/prefix" \
  -DCMAKE_INSTALL_PREFIX="$tmp/acme" -DCMAKE_BUILD_TYPE=Release > "$tmp/configure.log"
if grep -E "^(OpenCV|GeographicLib)_DIR:" "$tmp/build/CMakeCache.txt" | grep -qv NOTFOUND; then
  fail "a plugin that asked for COMPONENTS json testing made the SDK look for OpenCV or GeographicLib"
fi
step "an unknown component is refused"
mkdir -p "$tmp/badcomp"
printf 'cmake_minimum_required(VERSION 3.22)\nproject(x CXX)\nfind_package(RoadworkSDK REQUIRED COMPONENTS telepathy)\n' \
  > "$tmp/badcomp/CMakeLists.txt"
if "$cmake" -S "$tmp/badcomp" -B "$tmp/badcomp/build" -DCMAKE_PREFIX_PATH="$tmp/prefix" > "$tmp/badcomp.log" 2>&1; then
  fail "find_package(RoadworkSDK COMPONENTS telepathy) succeeded"
fi
grep -q "unknown component 'telepathy'" "$tmp/badcomp.log" || { cat "$tmp/badcomp.log"; fail "no clear message"; }

step "the geo and opencv components, found without any path of this machine"
mkdir -p "$tmp/geo"
cat > "$tmp/geo/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.22)
project(geo_user CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(RoadworkSDK 0.1 REQUIRED COMPONENTS geo opencv)
add_executable(zone zone.cpp)
target_link_libraries(zone PRIVATE RoadworkSDK::geo RoadworkSDK::opencv)
CMAKE
cat > "$tmp/geo/zone.cpp" <<'CPP'
#include <cstdio>
#include <roadwork/geo.h>
#include <roadwork/opencv.h>
int main() {
  roadwork::GeoOrigin berlin{52.45, 13.29, 50.0};
  std::printf("%s\n", roadwork::geo::LocalFrame(berlin).utm_zone_name().c_str());
}
CPP
"$cmake" -S "$tmp/geo" -B "$tmp/geo/build" -DCMAKE_PREFIX_PATH="$tmp/prefix" > "$tmp/geo.log" 2>&1 || { cat "$tmp/geo.log"; fail "geo"; }
"$cmake" --build "$tmp/geo/build" > "$tmp/geo_build.log" 2>&1 || { cat "$tmp/geo_build.log"; fail "geo build"; }
[ "$("$tmp/geo/build/zone")" = "33N" ] || fail "the geo component's program gave the wrong UTM zone"

step "build, unit-test and install the plugin into its own prefix $tmp/acme"
"$cmake" --build "$tmp/build" -j2 > "$tmp/build.log"
"$tmp/build/acme_tests" > "$tmp/tests.log" || { cat "$tmp/tests.log"; fail "unit tests"; }
"$cmake" --install "$tmp/build" > "$tmp/acme_install.log"
plugin="$tmp/acme/lib/roadwork/plugins/libacme_detections.so"
[ -f "$plugin" ] || fail "the plugin did not install under its own prefix ($plugin)"
[ ! -e "$tmp/prefix/lib/roadwork/plugins/libacme_detections.so" ] || fail "the plugin installed into the SDK's prefix"

step "point the installed roadwork at it with a plugin-path file"
export ROADWORK_CONFIG_DIR="$tmp/config"
mkdir -p "$ROADWORK_CONFIG_DIR"
echo "$tmp/acme/lib/roadwork/plugins   # ACME's plugins" > "$ROADWORK_CONFIG_DIR/plugin-path"
# Whole listings into variables first: `grep -q` quits at its first match, and under pipefail the
# writer's SIGPIPE would fail the pipeline once the listing outgrows the pipe.
described=$("$tmp/prefix/bin/roadwork" plugins acme.match_recorder)
grep -q "MATCHES" <<<"$described" || fail "acme.match_recorder not found"
listed=$("$tmp/prefix/bin/roadwork" plugins)
grep -q "example.counter" <<<"$listed" || fail "the installed plugins do not load"

step "the example's own graph"
"$tmp/prefix/bin/roadwork" run "$src/examples/out_of_tree_plugin/graph.yaml" --out "$tmp/out" --quiet
# Three detections pass the default thresholds (0.92 barrier, 0.81 panel, 0.95 cone).
lines=$(tail -n +2 "$tmp/out/detections.csv" | wc -l)
[ "$lines" = 3 ] || { cat "$tmp/out/detections.csv"; fail "expected 3 detections, got $lines"; }

step "a copy of the installed sim_oracle.yaml, with the recorder added, run from another folder"
mkdir -p "$tmp/mine"
cp "$tmp/prefix/share/roadwork/graphs/sim_oracle.yaml" "$tmp/mine/with_recorder.yaml"
cat >> "$tmp/mine/with_recorder.yaml" <<'EOF'

  - name: recorder
    type: acme.match_recorder
    inputs: {MATCHES: matches, ODOM: odom}
EOF
streams=$("$tmp/prefix/bin/roadwork" graph streams "$tmp/mine/with_recorder.yaml")
grep -q "recorder.MATCHES (sync)" <<<"$streams" \
  || fail "graph streams does not show the recorder on 'matches'"
(cd "$tmp/mine" && "$tmp/prefix/bin/roadwork" run with_recorder.yaml --set render=false --set video= \
  --out "$tmp/mine/out" --quiet) || fail "the copied graph did not run"
frames=$(wc -l < "$tmp/mine/out/matches.jsonl")
[ "$frames" -gt 50 ] || fail "expected the recorder to write a line per frame with matches, got $frames"
head -n 1 "$tmp/mine/out/matches.jsonl" | grep -q '"contour_world"' || fail "no contour in the recorded matches"
grep -q '"FeatureCollection"' "$tmp/mine/out/roadworks.geojson" || fail "the copied graph wrote no roadworks"
echo "out-of-tree plugin built against the installed SDK, installed under its own prefix, found through the" \
  "plugin-path file and run in a copied shipped graph by the installed roadwork ($frames frames recorded)"
