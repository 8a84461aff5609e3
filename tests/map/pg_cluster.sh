#!/usr/bin/env bash
# A throwaway PostgreSQL + PostGIS cluster for the map's tests, CI and benchmarks.
#
#   tests/map/pg_cluster.sh start DIR   initdb in DIR, start the server, create roadwork_test;
#                                       prints the libpq conninfo to use
#   tests/map/pg_cluster.sh stop DIR    stop the server and remove DIR
#
# The server listens on no TCP port, only on a unix socket in DIR, and trusts every local user
# (it holds test data only). PostgreSQL refuses to run as root, so under root the cluster belongs
# to the `postgres` user (runuser); otherwise to the user who runs this. A DIR left by a killed
# run is stopped and removed first. PG_BIN overrides where initdb and pg_ctl are looked for.
set -euo pipefail

readonly PORT=5432
readonly DB=roadwork_test
me="$(basename "$0")"

die() {
  echo "$me: $*" >&2
  exit 1
}

usage() {
  echo "usage: $me start DIR | stop DIR" >&2
  exit 2
}

find_bindir() {
  if [ -n "${PG_BIN:-}" ]; then
    [ -x "$PG_BIN/initdb" ] || die "PG_BIN=$PG_BIN has no initdb"
    echo "$PG_BIN"
    return
  fi
  local d
  # Debian keeps the server binaries out of PATH, one folder per major version
  # (/usr/lib/postgresql/15/bin); take the newest, comparing the versions as numbers (9.6 < 15).
  for d in $(printf "%s\n" /usr/lib/postgresql/*/bin | sort -V -r); do
    if [ -x "$d/initdb" ] && [ -x "$d/pg_ctl" ]; then
      echo "$d"
      return
    fi
  done
  if command -v initdb >/dev/null && command -v pg_ctl >/dev/null; then
    dirname "$(command -v initdb)"
    return
  fi
  die "the PostgreSQL server is not installed (no initdb/pg_ctl in /usr/lib/postgresql/*/bin or PATH); on Debian 12: apt-get install postgresql-15 postgresql-15-postgis-3"
}

# Runs a command as the cluster's owner, from / (the caller's folder may be closed to it).
as_owner() {
  if [ "$(id -u)" -eq 0 ]; then
    (cd / && runuser -u postgres -- "$@")
  else
    "$@"
  fi
}

# Whether DIR is something this script made: a cluster, a link to one, or an empty folder. Any
# other DIR is refused rather than removed.
is_ours() {
  local dir="$1"
  if [ -L "$dir" ]; then
    case "$(readlink "$dir")" in
      /tmp/roadwork-pg.*) return 0 ;;
      *) return 1 ;;
    esac
  fi
  [ -d "$dir" ] || return 1
  [ -f "$dir/initdb.log" ] || [ -f "$dir/data/PG_VERSION" ] || [ -z "$(ls -A "$dir")" ]
}

stop_cluster() {
  local dir="$1" bindir="$2"
  [ -e "$dir" ] || [ -L "$dir" ] || return 0
  is_ours "$dir" || die "$dir exists and is not a throwaway cluster; not removing it"
  local real
  real="$(readlink -f "$dir" 2>/dev/null || echo "$dir")"
  if [ -f "$real/data/postmaster.pid" ]; then
    # Fast shutdown; a server that does not go in time is stopped immediately.
    as_owner "$bindir/pg_ctl" -D "$real/data" -m fast -w -t 30 stop >/dev/null 2>&1 ||
      as_owner "$bindir/pg_ctl" -D "$real/data" -m immediate -w -t 30 stop >/dev/null 2>&1 || true
  fi
  if [ -L "$dir" ]; then
    case "$real" in
      /tmp/roadwork-pg.*) rm -rf "$real" ;;
    esac
    rm -f "$dir"
  else
    rm -rf "$dir"
  fi
}

start_cluster() {
  local dir="$1" bindir="$2"
  case "$dir" in
    /*) ;;
    *) dir="$PWD/$dir" ;;
  esac
  case "$dir" in
    *[[:space:]\'\"\\]*) die "DIR '$dir' has spaces or quotes; use a plain path" ;;
  esac
  # The socket's path (DIR/.s.PGSQL.5432) must fit the 108 bytes of sun_path.
  [ ${#dir} -le 90 ] || die "DIR '$dir' is too long for a unix socket path (at most 90 characters)"

  local sharedir
  sharedir="$("$bindir/pg_config" --sharedir 2>/dev/null || true)"
  if [ -n "$sharedir" ] && [ ! -f "$sharedir/extension/postgis.control" ]; then
    die "PostGIS is not installed for the server in $bindir ($sharedir/extension/postgis.control is missing); on Debian 12: apt-get install postgresql-15-postgis-3"
  fi

  stop_cluster "$dir" "$bindir"
  mkdir -p "$(dirname "$dir")"
  local cluster="$dir"
  if [ "$(id -u)" -eq 0 ]; then
    id postgres >/dev/null 2>&1 || die "run as root, the cluster needs a 'postgres' user to own it (the postgresql package creates one)"
    if ! runuser -u postgres -- test -x "$(dirname "$dir")"; then
      # The postgres user cannot reach DIR (e.g. a checkout under /root): keep the cluster in
      # /tmp and make DIR a link to it, so the conninfo still names DIR.
      cluster="$(mktemp -d /tmp/roadwork-pg.XXXXXX)"
      ln -s "$cluster" "$dir"
    else
      mkdir "$dir"
    fi
    chown postgres: "$cluster"
  else
    mkdir "$dir"
  fi
  chmod 700 "$cluster"

  local log="$cluster/initdb.log"
  as_owner "$bindir/initdb" -D "$cluster/data" -A trust -U postgres -E UTF8 --locale=C --no-sync \
    >"$log" 2>&1 || { cat "$log" >&2; die "initdb failed in $cluster/data"; }
  cat >>"$cluster/data/postgresql.conf" <<EOF
# throwaway test cluster ($me)
listen_addresses = ''
unix_socket_directories = '$cluster'
port = $PORT
fsync = off
synchronous_commit = off
full_page_writes = off
max_connections = 200
EOF
  as_owner "$bindir/pg_ctl" -D "$cluster/data" -l "$cluster/server.log" -w -t 60 start >/dev/null ||
    { cat "$cluster/server.log" >&2 || true; die "the server did not start (log above: $cluster/server.log)"; }
  as_owner "$bindir/createdb" -h "$cluster" -p "$PORT" -U postgres "$DB" ||
    die "cannot create database $DB"
  echo "host=$dir port=$PORT dbname=$DB user=postgres"
}

[ $# -eq 2 ] || usage
bindir="$(find_bindir)"
case "$1" in
  start) start_cluster "$2" "$bindir" ;;
  stop)
    case "$2" in
      /*) stop_cluster "$2" "$bindir" ;;
      *) stop_cluster "$PWD/$2" "$bindir" ;;
    esac
    ;;
  *) usage ;;
esac
