#!/usr/bin/env python3
"""Validates WZDx 4.2 Work Zone Feeds against the official JSON schemas, offline.

usage: validate_wzdx.py [--shared DIR] [--with-controls] PATH... [--expect NAME...]

PATH is a feed file, or a folder whose *.geojson files are all feeds. The schemas come from
DIR/wzdx/schemas/4.2/ and the GeoJSON geometry stand-ins from DIR/wzdx/geojson/ (DIR defaults to
the `shared` folder beside the repository). Every `$ref` resolves by `$id` to those files; a
reference to anything else is an error, never a download.

--with-controls first checks the validator itself: the official examples in DIR/wzdx/examples/
must pass, and feeds broken on purpose (a missing required field, a value outside an enum, a
Polygon geometry, a date that is not RFC 3339) must each fail.
--expect names files that the folders must hold, so that a test writing none is noticed.

Exit status: 0 every feed valid; 1 a feed invalid (its file and the failing JSON path are
printed) or a control failed; 2 bad usage or no schemas where they were expected.
"""

import argparse
import copy
import datetime
import glob
import importlib.metadata
import json
import os
import re
import sys

import jsonschema
from jsonschema.exceptions import best_match

FEED_SCHEMA_ID = "https://raw.githubusercontent.com/usdot-jpo-ode/wzdx/main/schemas/4.2/WorkZoneFeed.json"
HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_SHARED = os.path.normpath(os.path.join(HERE, "..", "..", "..", "shared"))


class Unavailable(Exception):
    pass


def load_schemas(shared):
    """Every schema of the WZDx and GeoJSON folders, keyed by its $id."""
    folders = [os.path.join(shared, "wzdx", "schemas", "4.2"), os.path.join(shared, "wzdx", "geojson")]
    for folder in folders:
        if not os.path.isdir(folder):
            raise Unavailable(
                "the WZDx 4.2 schemas were expected in %s (the shared folder beside the repository, "
                "../shared/wzdx/; pass --shared DIR if it is elsewhere)" % folder)
    store = {}
    for folder in folders:
        for path in sorted(glob.glob(os.path.join(folder, "*.json"))):
            with open(path, encoding="utf-8") as f:
                schema = json.load(f)
            if "$id" not in schema:
                raise Unavailable("%s has no $id" % path)
            store[schema["$id"]] = schema
    if FEED_SCHEMA_ID not in store:
        raise Unavailable("no schema with $id %s in %s" % (FEED_SCHEMA_ID, folders[0]))
    return store


# ---- formats -------------------------------------------------------------------------------------
# Debian's python3-jsonschema checks "date-time" only with an optional package installed; the
# feed's dates matter, so these checks are the validator's own.

RFC3339 = re.compile(r"^(\d{4})-(\d{2})-(\d{2})[Tt](\d{2}):(\d{2}):(\d{2})(\.\d+)?([Zz]|[+-](\d{2}):(\d{2}))$")


def is_date_time(value):
    if not isinstance(value, str):
        return True  # "format" constrains strings only
    m = RFC3339.match(value)
    if not m:
        return False
    year, month, day, hour, minute, second = (int(m.group(i)) for i in range(1, 7))
    try:
        datetime.date(year, month, day)
    except ValueError:
        return False
    if hour > 23 or minute > 59 or second > 60:  # 60: a leap second
        return False
    if m.group(9) is not None and (int(m.group(9)) > 23 or int(m.group(10)) > 59):
        return False
    return True


def is_email(value):
    return not isinstance(value, str) or re.match(r"^[^@\s]+@[^@\s]+\.[^@\s]+$", value) is not None


def is_uri(value):
    return not isinstance(value, str) or re.match(r"^[A-Za-z][A-Za-z0-9+.-]*:[^\s]*$", value) is not None


def format_checker():
    checker = jsonschema.FormatChecker()
    checker.checks("date-time")(is_date_time)
    checker.checks("email")(is_email)
    checker.checks("uri")(is_uri)
    return checker


# ---- the validator -------------------------------------------------------------------------------

def refuse_download(uri):
    raise jsonschema.exceptions.RefResolutionError(
        "%s is not among the local schemas (references are never fetched over the network)" % uri)


def jsonschema_version():
    try:
        return tuple(int(x) for x in importlib.metadata.version("jsonschema").split(".")[:2])
    except Exception:
        return (0, 0)


def make_validator(store):
    schema = store[FEED_SCHEMA_ID]
    cls = jsonschema.Draft7Validator
    if jsonschema_version() >= (4, 18):
        # Newer jsonschema resolves through a `referencing` registry; RefResolver is deprecated there.
        from referencing import Registry, Resource
        from referencing.exceptions import NoSuchResource
        from referencing.jsonschema import DRAFT7

        def retrieve(uri):
            raise NoSuchResource(ref=uri)

        registry = Registry(retrieve=retrieve).with_resources(
            (uri, Resource.from_contents(s, default_specification=DRAFT7))
            for uri, s in store.items())
        return cls(schema, registry=registry, format_checker=format_checker())
    resolver = jsonschema.RefResolver(base_uri=FEED_SCHEMA_ID, referrer=schema, store=dict(store),
                                      handlers={"http": refuse_download, "https": refuse_download})
    return cls(schema, resolver=resolver, format_checker=format_checker())


def json_path(parts):
    out = "$"
    for p in parts:
        out += "[%d]" % p if isinstance(p, int) else "." + str(p)
    return out


def deepest(error):
    """The most specific reason under a oneOf/anyOf/allOf failure: in a oneOf or anyOf, the branch
    that came closest (fewest failures), so that a work zone's error is not reported as "a detour
    was expected"."""
    while error.context:
        candidates = list(error.context)
        if error.validator in ("oneOf", "anyOf"):
            branches = {}
            for e in candidates:
                branches.setdefault(e.relative_schema_path[0], []).append(e)
            candidates = min(branches.values(), key=len)
        inner = best_match(candidates)
        if inner is None:
            break
        error = inner
    return error


def problems(validator, doc):
    """Each failure as "JSON path: message", the path pointing at the innermost failing value."""
    out = []
    for error in sorted(validator.iter_errors(doc), key=lambda e: [str(p) for p in e.absolute_path]):
        inner = deepest(error)
        where = json_path(inner.absolute_path)
        text = inner.message
        if len(text) > 300:
            text = text[:300] + "..."
        line = "%s: %s" % (where, text)
        if line not in out:
            out.append(line)
    return out


def load_feed(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def validate_files(validator, paths):
    """Prints each file's verdict; returns how many were invalid."""
    bad = 0
    for path in paths:
        try:
            doc = load_feed(path)
        except (OSError, ValueError) as e:
            print("INVALID %s: not readable as JSON: %s" % (path, e))
            bad += 1
            continue
        found = problems(validator, doc)
        if found:
            bad += 1
            print("INVALID %s" % path)
            for p in found[:20]:
                print("  %s" % p)
            if len(found) > 20:
                print("  ... and %d more" % (len(found) - 20))
        else:
            print("valid   %s (%d road events)" % (path, len(doc.get("features", []))))
    return bad


# ---- controls ------------------------------------------------------------------------------------

def broken_feeds(example):
    """(what is wrong, feed) pairs, each one change away from a valid feed."""
    def changed(edit):
        doc = copy.deepcopy(example)
        edit(doc)
        return doc

    first = lambda d: d["features"][0]["properties"]
    return [
        ("no feed_info", changed(lambda d: d.pop("feed_info"))),
        ("event_type 'roadwork'", changed(lambda d: first(d)["core_details"].__setitem__("event_type", "roadwork"))),
        ("no end_date", changed(lambda d: first(d).pop("end_date"))),
        ("vehicle_impact 'some'", changed(lambda d: first(d).__setitem__("vehicle_impact", "some"))),
        ("direction 'north'", changed(lambda d: first(d)["core_details"].__setitem__("direction", "north"))),
        ("road_names empty", changed(lambda d: first(d)["core_details"].__setitem__("road_names", []))),
        ("a Polygon geometry", changed(lambda d: d["features"][0].__setitem__(
            "geometry", {"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [1, 1], [0, 0]]]}))),
        ("update_date 'yesterday'", changed(lambda d: d["feed_info"].__setitem__("update_date", "yesterday"))),
        ("start_date without a zone", changed(lambda d: first(d).__setitem__("start_date", "2026-12-22T10:00:00"))),
        ("start_date on 30 February", changed(lambda d: first(d).__setitem__("start_date", "2026-02-30T10:00:00Z"))),
        ("no is_end_date_verified", changed(lambda d: first(d).pop("is_end_date_verified"))),
        ("version 'four'", changed(lambda d: d["feed_info"].__setitem__("version", "four"))),
    ]


def run_controls(validator, shared):
    failures = []
    examples = sorted(glob.glob(os.path.join(shared, "wzdx", "examples", "*.geojson")))
    if not examples:
        failures.append("no official examples in %s" % os.path.join(shared, "wzdx", "examples"))
    for path in examples:
        found = problems(validator, load_feed(path))
        if found:
            failures.append("the official example %s was rejected: %s" % (path, found[0]))
    if examples:
        # The plainest example with the fields every mutation touches.
        base = load_feed(os.path.join(shared, "wzdx", "examples", "scenario1_simple_linestring_example.geojson"))
        for what, doc in broken_feeds(base):
            if not problems(validator, doc):
                failures.append("a feed with %s was accepted" % what)
    for f in failures:
        print("CONTROL FAILED: %s" % f)
    if not failures:
        print("controls: %d official examples valid, every broken feed rejected" % len(examples))
    return not failures


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("paths", nargs="+", metavar="PATH", help="feed files or folders of *.geojson feeds")
    parser.add_argument("--shared", default=DEFAULT_SHARED, help="the shared folder holding wzdx/ (default %(default)s)")
    parser.add_argument("--with-controls", action="store_true", help="check the examples and broken feeds first")
    parser.add_argument("--expect", nargs="+", default=[], metavar="NAME", help="files the folders must hold")
    args = parser.parse_args()

    try:
        store = load_schemas(args.shared)
    except Unavailable as e:
        print("error: %s" % e, file=sys.stderr)
        return 2
    validator = make_validator(store)

    if args.with_controls and not run_controls(validator, args.shared):
        return 1

    files = []
    for p in args.paths:
        if os.path.isdir(p):
            files.extend(sorted(glob.glob(os.path.join(p, "*.geojson"))))
        elif os.path.isfile(p):
            files.append(p)
        else:
            print("error: %s: no such file or folder" % p, file=sys.stderr)
            return 2
    names = {os.path.basename(f) for f in files}
    missing = [n for n in args.expect if n not in names]
    if missing:
        print("error: expected feeds missing from %s: %s" % (", ".join(args.paths), ", ".join(missing)))
        return 1
    if not files:
        print("error: no feeds (*.geojson) in %s" % ", ".join(args.paths))
        return 1

    bad = validate_files(validator, files)
    print("%d of %d feeds valid" % (len(files) - bad, len(files)))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
