# Shared by scripts/demo and scripts/test: install what is missing, configure, build.
# Sourced, not run.

ROADWORK_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
ROADWORK_BUILD="${ROADWORK_BUILD:-$ROADWORK_ROOT/build}"
ROADWORK_JOBS="${ROADWORK_JOBS:-$(nproc)}"

# Debian 12 packages the project builds, tests and trains with.
ROADWORK_PACKAGES=(
  build-essential cmake git pkg-config ccache
  libopencv-dev libeigen3-dev libgeographiclib-dev libyaml-cpp-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libtorch-dev
  libfastrtps-dev libfastcdr-dev fastddsgen libsqlite3-dev libzstd-dev liblz4-dev zlib1g-dev
  libpcl-dev clang libclang-rt-14-dev
  libgdal-dev libpq-dev postgresql-15 postgresql-15-postgis-3 libcpp-httplib-dev libjs-leaflet chromium
  python3 python3-numpy python3-torch python3-onnx python3-matplotlib python3-opencv python3-yaml python3-jsonschema
)

roadwork_install_packages() {
  local missing=()
  for p in "${ROADWORK_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "roadwork: installing ${missing[*]}" >&2
  local sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y --no-install-recommends "${missing[@]}"
}

roadwork_build() {
  cmake -S "$ROADWORK_ROOT" -B "$ROADWORK_BUILD" -DCMAKE_BUILD_TYPE="${ROADWORK_BUILD_TYPE:-RelWithDebInfo}"
  cmake --build "$ROADWORK_BUILD" -j "$ROADWORK_JOBS"
}
