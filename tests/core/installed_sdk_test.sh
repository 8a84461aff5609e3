#!/usr/bin/env bash
# Installs roadwork into a temporary prefix, builds the out-of-tree example plugin against the
# installed SDK, runs its unit test and a graph with the installed `roadwork`.
set -euo pipefail
src=$1 build=$2 cmake=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$cmake" --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log"
"$cmake" -S "$src/examples/out_of_tree_plugin" -B "$tmp/build" -DCMAKE_PREFIX_PATH="$tmp/prefix" \
  -DCMAKE_BUILD_TYPE=Release > "$tmp/configure.log"
"$cmake" --build "$tmp/build" -j2 > "$tmp/build.log"
"$tmp/build/acme_detections_test"
export ROADWORK_PLUGIN_PATH="$tmp/build"
"$tmp/prefix/bin/roadwork" plugins acme.score_filter | grep -q "min_score"
"$tmp/prefix/bin/roadwork" plugins | grep -q "example.counter"   # the installed plugins load too
"$tmp/prefix/bin/roadwork" run "$src/examples/out_of_tree_plugin/graph.yaml" --out "$tmp/out" --quiet
# Three detections pass the default thresholds (0.92 barrier, 0.81 panel, 0.95 cone).
lines=$(tail -n +2 "$tmp/out/detections.csv" | wc -l)
if [ "$lines" != 3 ]; then
  echo "expected 3 detections, got $lines:"; cat "$tmp/out/detections.csv"; exit 1
fi
echo "out-of-tree plugin built against the installed SDK and ran in the installed runtime"
