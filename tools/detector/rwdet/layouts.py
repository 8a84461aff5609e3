"""Random training layouts for the simulator: roads (straight or curved, optionally a side street)
with sites drawn from the simulator's RSA generators (lane closures with barrier rows, panels or
cones, shoulder closures, excavations, barrier rows across a side street) and look-alike
distractors. The scenario suite has a dozen drives; a detector trained on those alone sees only a
dozen barrier rows. The layouts are written as scenario files and rendered like the suite; the
held-out suite scenarios stay unseen (nothing here reads them).

    layouts = write_layouts(out_dir, count, seed, validate=lambda path: ok)
"""
import os

import numpy as np


def _fmt(v):
    return f"{v:.2f}".rstrip("0").rstrip(".") if isinstance(v, float) else str(v)


def _yaml(obj, indent=0):
    """Just enough YAML for scenario files: dicts, lists, scalars (flow style for small items)."""
    pad = " " * indent
    out = []
    if isinstance(obj, dict):
        for k, v in obj.items():
            if isinstance(v, (dict, list)) and not _flow(v):
                out.append(f"{pad}{k}:")
                out.append(_yaml(v, indent + 2))
            else:
                out.append(f"{pad}{k}: {_inline(v)}")
    else:
        for v in obj:
            if isinstance(v, dict) and not _flow(v):
                first, *rest = _yaml(v, indent + 2).split("\n")
                out.append(f"{pad}- {first.strip()}")
                out += rest
            else:
                out.append(f"{pad}- {_inline(v)}")
    return "\n".join(out)


def _flow(v):
    return len(_inline(v)) <= 100


def _inline(v):
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k}: {_inline(x)}" for k, x in v.items()) + "}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_inline(x) for x in v) + "]"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (float, np.floating)):
        return _fmt(float(v))
    return str(v)


def layout(rng, index, prefix="train_layout", parked_rows=False, max_sites=3, clear_rows=False, two_tone=False):
    """One random scenario (a dict in the scenario file's shape), named <prefix>_NNN, with at most
    max_sites sites; with parked_rows, also one to three rows of parked cars at the kerb, away
    from the sites (fewer sites leave more room for them). With clear_rows, a row is placed only
    where it overlaps no distractor already there. The simulator rejects overlapping objects and
    a rejected layout is redrawn, so without it few rows survive (3 rows in 16 one-site layouts,
    19 with it). It is off by default because the shipped weights' dusk layouts were drawn
    without it (9 of 20 have rows). With two_tone, each row is written car by car, red and white
    cars in turn: a red body beside a white one 40-50 m ahead is what a barrier's stripes look
    like, and with the stock paint (one car in nine white, two red) few rows hold that pair.
    Either flag changes the random draw only when set: layouts without them stay as they were."""
    u = lambda a, b: float(rng.uniform(a, b))  # noqa: E731
    style = str(rng.choice(["urban", "suburban", "rural", "motorway"], p=[0.4, 0.25, 0.15, 0.2]))
    motorway = style == "motorway"
    nr = int(rng.choice([1, 2, 2, 3])) if not motorway else int(rng.choice([2, 3]))
    nl = 0 if motorway else int(rng.choice([0, 1, 1, 2]))
    w = round(u(3.5, 3.75) if motorway else u(3.0, 3.5), 2)
    road = {"id": "main", "lanes_right": nr, "lanes_left": nl, "lane_width": w}
    shoulder = round(u(2.0, 3.0), 2) if motorway or rng.random() < 0.15 else 0.0
    if shoulder:
        road["shoulder_right"] = shoulder
    if motorway:
        road.update({"shoulder_left": 0.75, "verge_right": round(u(2, 4), 1), "verge_left": 2.0, "marking": "motorway"})
        walk_r = walk_l = 0.0
    else:
        walk_r = round(u(2.5, 4.5), 1) if rng.random() < 0.8 else 0.0
        walk_l = round(u(2.5, 4.0), 1) if rng.random() < 0.7 else 0.0
        road.update({"sidewalk_right": walk_r, "sidewalk_left": walk_l,
                     "verge_right": round(u(0.5, 3), 1), "verge_left": round(u(0.5, 3), 1)})
    a, b = round(u(60, 140)), round(u(80, 160))
    segments = [{"straight": a}]
    if rng.random() < 0.6:
        radius = round(u(60, 200) if rng.random() < 0.5 else u(200, 600))
        arc = round(min(u(60, 200), 1.4 * radius))
        segments.append({"arc": {"length": arc, "radius": radius, "turn": str(rng.choice(["left", "right"]))}})
    else:
        arc = 0
    segments.append({"straight": b})
    length = a + arc + b
    road["segments"] = segments
    roads = [road]
    ego = int(rng.integers(1, nr + 1))
    speed = 100 if motorway else 50
    right_edge = -nr * w
    paved_right = right_edge - shoulder
    paved_left = nl * w

    sites, taken = [], []
    s = round(u(45, 80))

    def lane_closure(element, side, k):
        nonlocal s
        ln = min(round(u(30, 50) if element == "cone" else u(35, 150)), int(length - 10 - s))
        site = {"name": f"site{len(sites)}", "type": "lane_closure", "generator":
                "cone_closure" if element == "cone" else "lane_closure", "from": s, "length": ln,
                "side": side, "lanes": k, "taper": round(u(6, 20)), "element": element,
                "offset": round(u(0.2, 0.5), 2)}
        if element == "cone":
            site["type"] = "cone_closure"
            site["spacing"] = 3
            del site["element"]
        if element == "panel":
            site["lights"] = bool(rng.random() < 0.5)
            site["spacing"] = round(u(8, 12), 1)
        if element != "cone" and rng.random() < 0.4:
            site["end_taper"] = round(u(5, 15))
        if element != "cone" and rng.random() < 0.3:
            site["end_row"] = "barrier"
        if element != "cone" and ln > 40 and k * w - site["offset"] > 3.5 and rng.random() < 0.3:
            site["work_area"] = "barrier"
        return site, ln

    n_sites = min(int(rng.choice([1, 2, 2, 3])), max_sites)
    for _ in range(n_sites):
        if s > length - 60:
            break
        options = []
        if ego > 1:
            options += [("right", "barrier", 3.0), ("right", "panel", 2.5), ("right", "cone", 0.6), ("lane_pit_right", None, 1.0)]
        if ego < nr:
            options += [("left", "barrier", 1.5), ("left", "panel", 1.2), ("lane_pit_left", None, 0.5)]
        if shoulder:
            options += [("shoulder", "panel", 0.8), ("shoulder", "barrier", 0.6)]
        if walk_r >= 2.5:
            options.append(("walk_pit_right", None, 1.0))
        if walk_l >= 2.5:
            options.append(("walk_pit_left", None, 0.5))
        if not options:
            break
        weights = np.array([o[2] for o in options])
        kind, element, _ = options[int(rng.choice(len(options), p=weights / weights.sum()))]
        if kind in ("right", "left"):
            kmax = ego - 1 if kind == "right" else nr - ego
            site, ln = lane_closure(element, kind, int(rng.integers(1, kmax + 1)))
        elif kind == "shoulder":
            ln = min(round(u(40, 120)), int(length - 10 - s))
            site = {"name": f"site{len(sites)}", "type": "shoulder_closure", "generator": "shoulder_closure",
                    "from": s, "length": ln, "taper": round(u(8, 20)), "element": element, "offset": round(u(0.2, 0.4), 2)}
        else:
            ln = round(u(6, 25))
            if kind == "lane_pit_right":
                lat = [right_edge + 0.4, right_edge + w - 0.5]
                panel, p0, p1 = "panel_pass_left", [s - round(u(8, 16)), right_edge + 0.2], [s - 2, right_edge + w - 0.6]
            elif kind == "lane_pit_left":
                lat = [-w + 0.5, -0.4]
                panel, p0, p1 = "panel_pass_right", [s - round(u(8, 16)), -0.2], [s - 2, -w + 0.6]
            elif kind == "walk_pit_right":
                lat = [paved_right - walk_r + 0.3, paved_right - 0.3]
                panel = None
            else:
                lat = [paved_left + 0.3, paved_left + walk_l - 0.3]
                panel = None
            site = {"name": f"site{len(sites)}", "type": "excavation", "generator": "excavation", "from": s,
                    "length": ln, "lateral": [round(lat[0], 2), round(lat[1], 2)]}
            if rng.random() < 0.3:
                site["sides"] = [str(x) for x in rng.choice(["front", "back", "left", "right"], 3, replace=False)]
            if panel and rng.random() < 0.7:
                site["objects"] = [{"class": panel, "between": [[p0[0], round(p0[1], 2)], [p1[0], round(p1[1], 2)]],
                                    "spacing": 4, "light": bool(rng.random() < 0.5)}]
        sites.append(site)
        taken.append((s - 20, s + ln + 20))
        s += ln + round(u(40, 90))

    # A side street closed by a barrier row (junction), sometimes.
    if not motorway and rng.random() < 0.25 and walk_r + walk_l > 0:
        side = "right" if walk_r > 0 else "left"
        at = round(u(0.3, 0.8) * a)
        if all(not (t0 <= at <= t1) for t0, t1 in taken):
            roads.append({"id": "side", "branch": {"road": "main", "s": at, "side": side}, "lanes_right": 1,
                          "lanes_left": 1, "lane_width": 3.0, "sidewalk_right": 2.5, "sidewalk_left": 2.5,
                          "segments": [{"straight": 60}]})
            block = {"name": f"site{len(sites)}", "type": "road_block", "generator": "road_block", "road": "side",
                     "from": round(u(3, 12))}
            if rng.random() < 0.5:
                block.update({"type": "intersection_blockage", "generator": "excavation", "length": round(u(5, 15)),
                              "lateral": [round(-u(2.0, 2.8), 2), round(u(2.0, 2.8), 2)]})
            sites.append(block)
            taken.append((at - 15, at + 15))

    # Look-alikes beside the road, away from the sites: red/white posts, orange bins, walls, cars.
    distractors = []
    free = lambda st: all(not (t0 - 10 <= st <= t1 + 10) for t0, t1 in taken)  # noqa: E731
    for _ in range(int(rng.integers(2, 7))):
        st = round(u(20, length - 50))
        if not free(st):
            continue
        right = rng.random() < 0.6
        if right and walk_r > 0:
            d = round(paved_right - u(0.4, walk_r - 0.4), 2)
        elif not right and walk_l > 0:
            d = round(paved_left + u(0.4, walk_l - 0.4), 2)
        elif motorway:
            d = round(paved_right - u(0.8, 1.8), 2)
        else:
            continue
        cls = str(rng.choice(["post", "bin", "pole", "parked_car", "wall"], p=[0.35, 0.25, 0.1, 0.15, 0.15]))
        if cls == "post":
            distractors.append({"class": "post", "from": st, "to": st + round(u(6, 20)), "d": d, "spacing": 2})
        elif cls == "wall":
            far = d - 0.6 if d < 0 else d + 0.6
            distractors.append({"class": "wall", "from": st, "to": st + round(u(10, 40)), "d": round(far, 2)})
        elif cls == "parked_car":
            if walk_r > 0 and right:
                distractors.append({"class": "parked_car", "s": st, "d": round(paved_right - 1.2, 2)})
        else:
            distractors.append({"class": cls, "s": st, "d": d})

    if parked_rows:
        # Car rears near the horizon are what a panel's red-and-white stripes are mistaken for.
        spots = []
        if shoulder:
            spots.append(round(right_edge - shoulder / 2, 2))
        if walk_r >= 2.5:
            spots.append(round(paved_right - 1.2, 2))
        if walk_l >= 2.5:
            spots.append(round(paved_left + 1.2, 2))
        rows = int(rng.integers(1, 4)) if spots else 0

        def clear(st, end, d):
            for x in distractors:
                if abs(x["d"] - d) < 2.5 and x.get("s", x.get("from")) - 8 <= end and x.get("to", x.get("s")) + 8 >= st:
                    return False
            return True

        for _ in range(8 * rows):
            if rows == 0:
                break
            run = round(u(20, 50))
            st = round(u(15, max(16.0, length - run - 20)))
            if not all(free(x) for x in (st, st + run / 2, st + run)):
                continue
            d = spots[int(rng.integers(len(spots)))]
            if clear_rows and not clear(st, st + run, d):
                continue
            rows -= 1
            row = {"class": "parked_car", "from": st, "to": st + run, "d": d,
                   "spacing": round(u(5.5, 7.5), 1), "yaw_deg": int(rng.choice([0, 180]))}
            distractors += _two_tone(rng, row) if two_tone else [row]

    sc = {"name": f"{prefix}_{index:03d}", "description": "generated training layout", "seed": int(rng.integers(1, 1 << 30)),
          "scenery": {"style": style}, "rig": {"preset": "madeingermany"}, "roads": roads,
          "route": {"road": "main", "lane": ego, "from": 10, "to": length - 15, "speed_kmh": speed}}
    if sites:
        sc["sites"] = sites
    if distractors:
        sc["distractors"] = distractors
    return sc


def _two_tone(rng, row):
    """The cars of a parked row as single placements at the simulator's row positions (n + 1
    cars, n = round(length / spacing)), red and white in turn from a random first colour."""
    n = max(1, round((row["to"] - row["from"]) / row["spacing"]))
    first = int(rng.integers(2))
    cars = []
    for i in range(n + 1):
        shades = ("red", "darkred") if (i + first) % 2 == 0 else ("white", "silver")
        cars.append({"class": "parked_car", "s": round(row["from"] + i * (row["to"] - row["from"]) / n, 2),
                     "d": row["d"], "yaw_deg": row["yaw_deg"], "color": shades[int(rng.integers(2))]})
    return cars


def write_layouts(out_dir, count, seed, validate=None, log=print, prefix="train_layout", parked_rows=False,
                  max_sites=3, clear_rows=False, two_tone=False):
    """Writes `count` valid layouts as out_dir/<prefix>_NNN.yaml; returns the paths. A layout
    the simulator rejects (validate(path) false) is redrawn from the same seeded stream."""
    os.makedirs(out_dir, exist_ok=True)
    rng = np.random.default_rng(seed)
    paths, rejected = [], 0
    while len(paths) < count:
        sc = layout(rng, len(paths), prefix, parked_rows, max_sites, clear_rows, two_tone)
        path = os.path.join(out_dir, f"{prefix}_{len(paths):03d}.yaml")
        with open(path, "w") as f:
            f.write("# Generated by tools/detector/rwdet/layouts.py (training data only).\n" + _yaml(sc) + "\n")
        if "sites" not in sc or (validate and not validate(path)):
            rejected += 1
            if rejected > 20 * count:
                raise RuntimeError("layouts: the simulator rejects almost every generated layout")
            continue
        paths.append(path)
    log(f"layouts: {count} generated in {out_dir} ({rejected} redrawn)")
    return paths
