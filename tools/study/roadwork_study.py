#!/usr/bin/python3
"""roadwork study: the paper-style accuracy study on the simulator's scenario suite.

Runs every scenario at each speed (LiDAR noise fixed at the reference value) and at each noise
(speed fixed at the reference value), once per detector graph, evaluates each run with
`roadwork eval --json` and writes into the output folder:

  study.md            the paper-style table (mean +- SD, max, sites found, false sites) and the
                      outline coverage per detector and condition, and per scenario
  study.csv           the same, one row per detector/speed/noise
  study.json          everything, including each run's eval output
  error_vs_speed.png  mean (SD bars) and max error against speed, one line per detector
  error_vs_noise.png  the same against LiDAR noise
  outline_vs_speed.png  outline coverage (all sites, worst site) against speed
  runs/<detector>/<scenario>/v<speed>_n<noise>/  each run's outputs, eval.json and map.png

Example:
  roadwork study --out out/study                     # full suite, oracle and embedded model
  roadwork study --detectors oracle --speeds 50 --noises 0.10 --scenarios scenarios/a.yaml
"""

import argparse
import concurrent.futures
import csv
import glob
import json
import math
import os
import re
import shutil
import statistics
import subprocess
import sys
import time

# The paper's pipeline with the oracle detector and with the embedded model, and the oracle with
# the curve-aware grouping rule (the paper's named limitation in bends).
DEFAULT_DETECTORS = ["oracle=graphs/sim_oracle.yaml", "oracle_curve_aware=graphs/sim_oracle_curve_aware.yaml",
                     "model=graphs/sim_demo.yaml"]


def fast_sets(detector):
    """Graph parameters added unless --no-fast: the oracle works from the simulator's truth boxes,
    so its runs skip camera rendering; no run needs the video."""
    return ["render=false", "video="] if detector.startswith("oracle") else ["video="]


def parse_args(argv):
    p = argparse.ArgumentParser(prog="roadwork study", description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__.split("\n\n", 1)[1])
    p.add_argument("--out", default="out/study", help="output folder (default out/study)")
    p.add_argument("--bin", default=None, help="folder holding roadwork and roadwork-eval (default: this script's)")
    p.add_argument("--detectors", nargs="+", default=DEFAULT_DETECTORS,
                   help="NAME=GRAPH pairs, or names out of: oracle, oracle_curve_aware, model (default all three)")
    p.add_argument("--scenarios", nargs="+", default=None,
                   help="scenario files (default: the suite, scenarios/*.yaml without those tagged long)")
    p.add_argument("--speeds", default="30,50,80,100", help="km/h, comma separated (default 30,50,80,100)")
    p.add_argument("--noises", default="0.05,0.10,0.20", help="LiDAR noise in m (default 0.05,0.10,0.20)")
    p.add_argument("--reference-speed", type=float, default=50.0, help="speed of the noise sweep (km/h)")
    p.add_argument("--reference-noise", type=float, default=0.10, help="noise of the speed sweep (m)")
    p.add_argument("--scenario-param", default="scenario", help="graph parameter naming the scenario")
    p.add_argument("--speed-param", default="speed_kmh", help="graph parameter for the speed")
    p.add_argument("--noise-param", default="noise_m", help="graph parameter for the LiDAR noise")
    p.add_argument("--set", action="append", default=[], metavar="K=V", help="extra --set for every run")
    p.add_argument("--no-fast", action="store_true",
                   help="do not add the per-detector speed-ups (oracle: render=false; all: video=\"\")")
    p.add_argument("--jobs", type=int, default=1, help="runs in parallel (default 1)")
    p.add_argument("--resume", action="store_true", help="keep runs whose eval.json exists")
    p.add_argument("--keep-outputs", action="store_true", help="keep videos and PNG frames of each run")
    return p.parse_args(argv)


def floats(text):
    return [float(x) for x in text.split(",") if x.strip()]


def find_bin(args):
    here = os.path.dirname(os.path.realpath(__file__))
    for d in ([args.bin] if args.bin else []) + [here, os.path.join(os.getcwd(), "build", "bin")]:
        if d and os.path.exists(os.path.join(d, "roadwork")) and os.path.exists(os.path.join(d, "roadwork-eval")):
            return d
    sys.exit("roadwork study: cannot find roadwork and roadwork-eval (use --bin DIR)")


def detectors(args):
    known = dict(d.split("=", 1) for d in DEFAULT_DETECTORS)
    out = []
    for d in args.detectors:
        name, graph = d.split("=", 1) if "=" in d else (d, known.get(d))
        if not graph:
            sys.exit("roadwork study: unknown detector '%s' (give NAME=GRAPH)" % d)
        if not os.path.exists(graph):
            sys.exit("roadwork study: graph file '%s' not found" % graph)
        out.append((name, graph))
    return out


def tagged_long(path):
    """Whether a scenario carries the tag `long` (drives for the memory benchmark)."""
    with open(path) as f:
        for line in f:
            m = re.match(r"\s*tags\s*:\s*\[(.*)\]", line)
            if m and "long" in [t.strip().strip("'\"") for t in m.group(1).split(",")]:
                return True
    return False


def suite():
    """Scenario files of the suite: short drives only."""
    return [f for f in sorted(glob.glob("scenarios/*.yaml")) if not tagged_long(f)]


def fmt(x, digits=3):
    return "n/a" if x is None else ("%.*f" % (digits, x))


def stats(errors):
    if not errors:
        return {"points": 0, "mean": None, "sd": None, "max": None}
    n = len(errors)
    mean = sum(errors) / n
    sd = math.sqrt(sum((e - mean) ** 2 for e in errors) / (n - 1)) if n > 1 else 0.0
    return {"points": n, "mean": mean, "sd": sd, "max": max(errors)}


class Run:
    def __init__(self, detector, graph, scenario, speed, noise, out_root):
        self.detector, self.graph, self.scenario, self.speed, self.noise = detector, graph, scenario, speed, noise
        stem = os.path.splitext(os.path.basename(scenario))[0]
        self.stem = stem
        self.dir = os.path.join(out_root, "runs", detector, stem, "v%g_n%g" % (speed, noise))
        self.eval = None
        self.stats = None
        self.error = None
        self.wall_s = None


def execute(run, args, bindir):
    eval_path = os.path.join(run.dir, "eval.json")
    if args.resume and os.path.exists(eval_path):
        with open(eval_path) as f:
            run.eval = json.load(f)
        stats_path = os.path.join(run.dir, "stats.json")
        if os.path.exists(stats_path):
            with open(stats_path) as f:
                run.stats = json.load(f)
        return run
    if os.path.exists(run.dir):
        shutil.rmtree(run.dir)
    os.makedirs(run.dir)
    cmd = [os.path.join(bindir, "roadwork"), "run", run.graph, "--quiet", "--out", run.dir,
           "--set", "%s=%s" % (args.scenario_param, os.path.abspath(run.scenario)),
           "--set", "%s=%g" % (args.speed_param, run.speed),
           "--set", "%s=%g" % (args.noise_param, run.noise)]
    for s in ([] if args.no_fast else fast_sets(run.detector)) + args.set:
        cmd += ["--set", s]
    t0 = time.time()
    r = subprocess.run(cmd, capture_output=True, text=True)
    run.wall_s = time.time() - t0
    with open(os.path.join(run.dir, "run.log"), "w") as f:
        f.write(" ".join(cmd) + "\n" + r.stdout + r.stderr)
    if r.returncode != 0:
        run.error = "roadwork run exit %d: %s" % (r.returncode, (r.stderr.strip().splitlines() or [""])[-1])
        return run
    stats_path = os.path.join(run.dir, "stats.json")
    if os.path.exists(stats_path):
        with open(stats_path) as f:
            run.stats = json.load(f)
    e = subprocess.run([os.path.join(bindir, "roadwork-eval"), "--truth", os.path.join(run.dir, "truth.geojson"),
                        "--detected", os.path.join(run.dir, "roadworks.geojson"), "--json",
                        "--map", os.path.join(run.dir, "map.png")], capture_output=True, text=True)
    if e.returncode != 0:
        run.error = "roadwork eval exit %d: %s" % (e.returncode, e.stderr.strip())
        return run
    run.eval = json.loads(e.stdout)
    with open(eval_path, "w") as f:
        json.dump(run.eval, f, indent=2)
    if not args.keep_outputs:
        for name in os.listdir(run.dir):
            path = os.path.join(run.dir, name)
            if name.endswith(".avi"):
                os.remove(path)
            elif os.path.isdir(path):
                shutil.rmtree(path)
    return run


def summarize(runs, detector_order):
    """Pools the points of all scenarios of one detector/speed/noise condition."""
    groups = {}
    for r in runs:
        groups.setdefault((r.detector, r.speed, r.noise), []).append(r)
    rows = []
    order = lambda item: (detector_order.index(item[0][0]), item[0][1], item[0][2])
    for (det, speed, noise), rs in sorted(groups.items(), key=order):
        errors, truth, found, false, missed, failed = [], 0, 0, 0, [], []
        frames, wall = 0, 0.0
        outline_len, covered_len, coverages, hull_max = 0.0, 0.0, [], []
        for r in rs:
            if r.eval is None:
                failed.append(r.stem)
                continue
            for s in r.eval["sites"]:
                errors += [s["errors_m"]["start"], s["errors_m"]["end"], s["errors_m"]["far_corner"]]
                o = s.get("outline")  # eval output of an older roadwork has none
                if o:
                    outline_len += o["truth_length_m"]
                    covered_len += o["covered_length_m"]
                    coverages.append((o["coverage"], "%s:%s" % (r.stem, s["name"] or s["site_id"])))
                    hull_max.append(o["hull_to_truth_max_m"])
            truth += r.eval["sites_truth"]
            found += r.eval["sites_found"]
            false += r.eval["sites_false"]
            missed += ["%s:%s" % (r.stem, m["name"] or m["site_id"]) for m in r.eval["missed_sites"]]
            if r.stats:
                frames += r.stats.get("frames", 0)
                wall += r.stats.get("wall_s", 0.0)
        st = stats(errors)
        rows.append({"detector": det, "speed_kmh": speed, "noise_m": noise, "runs": len(rs), "failed_runs": failed,
                     "points": st["points"], "mean_error_m": st["mean"], "sd_error_m": st["sd"],
                     "median_error_m": statistics.median(errors) if errors else None,
                     "quartiles_m": statistics.quantiles(errors, n=4)[::2] if len(errors) > 1 else None,
                     "max_error_m": st["max"], "sites_truth": truth, "sites_found": found, "sites_false": false,
                     "missed": missed, "frames_per_s": frames / wall if wall > 0 else None,
                     "outline_coverage": covered_len / outline_len if outline_len > 0 else None,
                     "outline_coverage_min": min(coverages)[0] if coverages else None,
                     "outline_worst_site": min(coverages)[1] if coverages else None,
                     "hull_to_truth_max_m": max(hull_max) if hull_max else None})
    return rows


def write_table(rows, runs, out, args, elapsed):
    lines = ["# Accuracy study", "",
             "Start, end and far-corner errors pooled over the scenarios of each condition (`roadwork eval`).",
             "Speed sweep at %g cm LiDAR noise, noise sweep at %g km/h." % (args.reference_noise * 100, args.reference_speed),
             "Outline: the share of the matched sites' true outlines within the tolerance of their hulls",
             "(all sites pooled by length, and the worst site), and the farthest a hull strays from its outline.",
             "", "| detector | speed km/h | noise cm | points | mean ± SD (m) | median (m) | max (m) | sites found | false sites "
             "| outline | worst site | hull max (m) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        ms = "n/a" if r["mean_error_m"] is None else "%.3f ± %.3f" % (r["mean_error_m"], r["sd_error_m"])
        worst = "n/a" if r["outline_coverage_min"] is None else "%.2f (%s)" % (r["outline_coverage_min"],
                                                                               r["outline_worst_site"])
        lines.append("| %s | %g | %g | %d | %s | %s | %s | %d / %d | %d | %s | %s | %s |" % (
            r["detector"], r["speed_kmh"], r["noise_m"] * 100, r["points"], ms, fmt(r["median_error_m"]),
            fmt(r["max_error_m"]), r["sites_found"], r["sites_truth"], r["sites_false"], fmt(r["outline_coverage"]),
            worst, fmt(r["hull_to_truth_max_m"], 2)))
    failed = [r for r in runs if r.error]
    if any(r["missed"] for r in rows):
        lines += ["", "Missed sites:", ""]
        for r in rows:
            if r["missed"]:
                lines.append("- %s %g km/h %g cm: %s" % (r["detector"], r["speed_kmh"], r["noise_m"] * 100,
                                                         ", ".join(r["missed"])))
    lines += ["", "## Per scenario", "",
              "| detector | scenario | speed km/h | noise cm | mean (m) | max (m) | found | false | outline |",
              "|---|---|---|---|---|---|---|---|---|"]
    for r in sorted(runs, key=lambda r: (r.detector, r.stem, r.speed, r.noise)):
        if r.eval is None:
            lines.append("| %s | %s | %g | %g | failed | | | | |" % (r.detector, r.stem, r.speed, r.noise * 100))
            continue
        e = r.eval
        lines.append("| %s | %s | %g | %g | %s | %s | %d / %d | %d | %s |" % (
            r.detector, r.stem, r.speed, r.noise * 100, fmt(e["mean_error_m"]), fmt(e["max_error_m"]),
            e["sites_found"], e["sites_truth"], e["sites_false"], fmt(e.get("outline_coverage_min"), 2)))
    if failed:
        lines += ["", "## Failed runs", ""] + ["- %s: %s" % (r.dir, r.error) for r in failed]
    lines += ["", "%d runs in %.0f s." % (len(runs), elapsed), ""]
    with open(os.path.join(out, "study.md"), "w") as f:
        f.write("\n".join(lines))
    with open(os.path.join(out, "study.csv"), "w", newline="") as f:
        w = csv.writer(f)
        keys = ["detector", "speed_kmh", "noise_m", "points", "mean_error_m", "sd_error_m", "median_error_m",
                "max_error_m", "sites_truth", "sites_found", "sites_false", "frames_per_s", "outline_coverage",
                "outline_coverage_min", "hull_to_truth_max_m"]
        w.writerow(keys)
        for r in rows:
            w.writerow([r[k] for k in keys])
    with open(os.path.join(out, "study.json"), "w") as f:
        json.dump({"conditions": rows,
                   "runs": [{"detector": r.detector, "scenario": r.scenario, "speed_kmh": r.speed, "noise_m": r.noise,
                             "dir": r.dir, "error": r.error, "eval": r.eval,
                             "frames_per_s": (r.stats or {}).get("frames_per_s")} for r in runs]}, f, indent=2)


def plot(rows, out, args):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    def one(key, fixed_key, fixed_value, xlabel, scale, name, title):
        # Left: the typical point (median, interquartile band), on the scale of the targets.
        # Right: mean and max on a log scale, where a few split or missed-end sites show.
        fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
        for det in [d for d in dict.fromkeys(r["detector"] for r in rows)]:
            pts = sorted((r[key] * scale, r) for r in rows
                         if r["detector"] == det and abs(r[fixed_key] - fixed_value) < 1e-9 and r["points"] > 0)
            if not pts:
                continue
            xs = [x for x, _ in pts]
            line, = ax.plot(xs, [r["median_error_m"] for _, r in pts], marker="o", label="%s median" % det)
            q = [r["quartiles_m"] or [r["median_error_m"]] * 2 for _, r in pts]
            ax.fill_between(xs, [a for a, _ in q], [b for _, b in q], color=line.get_color(), alpha=0.15)
            ax2.plot(xs, [r["mean_error_m"] for _, r in pts], marker="o", color=line.get_color(), label="%s mean" % det)
            ax2.plot(xs, [r["max_error_m"] for _, r in pts], marker="x", linestyle="--", color=line.get_color(),
                     label="%s max" % det)
        for a in (ax, ax2):
            a.axhline(0.15, color="grey", linewidth=0.8, linestyle=":", label="target mean 0.15 m")
            a.axhline(0.5, color="grey", linewidth=0.8, linestyle="--", label="target max 0.5 m")
            a.axhline(0.32, color="black", linewidth=0.8, linestyle="-.", label="paper mean 0.32 m")
            a.set_xlabel(xlabel)
            a.grid(alpha=0.3)
            a.legend(fontsize=7)
        ax.set_ylabel("error (m), median and quartiles")
        ax.set_ylim(0, 0.6)
        ax2.set_ylabel("error (m), log scale")
        ax2.set_yscale("log")
        fig.suptitle(title)
        fig.tight_layout()
        fig.savefig(os.path.join(out, name), dpi=110)
        plt.close(fig)

    # Outline coverage against speed: pooled and the worst site, with the target.
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for det in dict.fromkeys(r["detector"] for r in rows):
        pts = sorted((r["speed_kmh"], r) for r in rows if r["detector"] == det
                     and abs(r["noise_m"] - args.reference_noise) < 1e-9 and r["outline_coverage"] is not None)
        if not pts:
            continue
        line, = ax.plot([x for x, _ in pts], [r["outline_coverage"] for _, r in pts], marker="o", label="%s, all sites" % det)
        ax.plot([x for x, _ in pts], [r["outline_coverage_min"] for _, r in pts], marker="x", linestyle="--",
                color=line.get_color(), label="%s, worst site" % det)
    ax.axhline(0.95, color="grey", linewidth=0.8, linestyle=":", label="target 0.95 per site")
    ax.set_xlabel("speed (km/h)")
    ax.set_ylabel("share of the true outline within tolerance")
    ax.set_ylim(0, 1.05)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title("Outline coverage vs speed (LiDAR noise %g cm)" % (args.reference_noise * 100))
    fig.tight_layout()
    fig.savefig(os.path.join(out, "outline_vs_speed.png"), dpi=110)
    plt.close(fig)

    one("speed_kmh", "noise_m", args.reference_noise, "speed (km/h)", 1.0, "error_vs_speed.png",
        "Start/end/far-corner error vs speed (LiDAR noise %g cm)" % (args.reference_noise * 100))
    one("noise_m", "speed_kmh", args.reference_speed, "LiDAR contour noise (cm)", 100.0, "error_vs_noise.png",
        "Start/end/far-corner error vs LiDAR noise (%g km/h)" % args.reference_speed)


def main(argv):
    args = parse_args(argv)
    bindir = find_bin(args)
    dets = detectors(args)
    scenarios = args.scenarios or suite()
    if not scenarios:
        sys.exit("roadwork study: no scenarios (run from the source tree or pass --scenarios)")
    for s in scenarios:
        if not os.path.exists(s):
            sys.exit("roadwork study: scenario '%s' not found" % s)
    speeds, noises = floats(args.speeds), floats(args.noises)
    conditions = [(v, args.reference_noise) for v in speeds]
    conditions += [(args.reference_speed, n) for n in noises if (args.reference_speed, n) not in conditions]
    os.makedirs(args.out, exist_ok=True)
    runs = [Run(d, g, s, v, n, args.out) for d, g in dets for s in scenarios for v, n in conditions]
    print("roadwork study: %d runs (%d detectors x %d scenarios x %d conditions), %d in parallel"
          % (len(runs), len(dets), len(scenarios), len(conditions), args.jobs), flush=True)
    t0 = time.time()
    done = 0
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        for r in pool.map(lambda r: execute(r, args, bindir), runs):
            done += 1
            what = r.error or ("%s%d/%d sites, %d false" % (
                "" if r.eval["points"] == 0 else "mean %s m, max %s m, " % (fmt(r.eval["mean_error_m"]),
                                                                          fmt(r.eval["max_error_m"])),
                r.eval["sites_found"], r.eval["sites_truth"], r.eval["sites_false"]))
            print("[%d/%d] %s %s %g km/h %g cm: %s" % (done, len(runs), r.detector, r.stem, r.speed, r.noise * 100, what),
                  flush=True)
    rows = summarize(runs, [d for d, _ in dets])
    write_table(rows, runs, args.out, args, time.time() - t0)
    plot(rows, args.out, args)
    with open(os.path.join(args.out, "study.md")) as f:
        print(f.read().split("## Per scenario")[0])
    print("roadwork study: results in %s" % args.out)
    return 1 if any(r.error for r in runs) else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
