#!/usr/bin/python3
"""bench_e2e: end-to-end figures of whole graphs, run through `roadwork run` (deterministic mode).

  bench_e2e throughput [--graphs G...] [--repeat N]
      replay throughput (frames/s, median of N runs) of each graph and the per-node latency
      breakdown from the run's stats.json (the median run)
  bench_e2e memory --scenario LONG.yaml [--graph G] [--check-at-s 600]
      peak RSS of one long drive, sampled while it runs: the peak after the first 10 min of
      sensor time against the peak at the end (>= 2 h); flat means within 10 %
  bench_e2e all --scenario LONG.yaml
      both

Run from the source tree root. Figures go to stdout and, with --json FILE, to a JSON file.
"""

import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import threading
import time

HERE = os.path.dirname(os.path.realpath(__file__))


def roadwork_bin(args):
    for d in ([args.bin] if args.bin else []) + [HERE, os.path.join(os.getcwd(), "build", "bin")]:
        if d and os.path.exists(os.path.join(d, "roadwork")):
            return os.path.join(d, "roadwork")
    sys.exit("bench_e2e: cannot find the roadwork executable (use --bin DIR)")


def sets(args):
    out = []
    for s in args.set:
        out += ["--set", s]
    return out


def run_once(exe, graph, extra, out_dir):
    cmd = [exe, "run", graph, "--quiet", "--out", out_dir] + extra
    t0 = time.time()
    with tempfile.TemporaryFile(mode="w+") as err:
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err)
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
        wall = time.time() - t0
        if proc.returncode != 0:
            err.seek(0)
            sys.exit("bench_e2e: %s failed (exit %d):\n%s" % (" ".join(cmd), proc.returncode, err.read()))
    with open(os.path.join(out_dir, "stats.json")) as f:
        stats = json.load(f)
    stats["process_wall_s"] = wall
    # CPU seconds of the run: on a machine shared with other work, frames per CPU second is the
    # steadier figure (OpenCV may use more than one thread, so it can also exceed the wall rate).
    stats["cpu_s"] = usage.ru_utime + usage.ru_stime
    # Time spent in nodes with inputs: what remains when the sources are recorded data, not a
    # simulator rendering frames.
    stats["pipeline_s"] = sum(n["calls"] * n["mean_us"] for n in stats["nodes"] if n["packets_in"] > 0) / 1e6
    stats["sources_s"] = sum(n["calls"] * n["mean_us"] for n in stats["nodes"] if n["packets_in"] == 0) / 1e6
    return stats


def latency_table(stats):
    nodes = stats["nodes"]
    total = sum(n["calls"] * n["mean_us"] for n in nodes) or 1.0
    rows = sorted(nodes, key=lambda n: -n["calls"] * n["mean_us"])
    lines = ["  %-30s %-24s %8s %10s %10s %10s %7s" % ("node", "type", "calls", "mean_us", "p99_us", "max_us", "share")]
    for n in rows:
        lines.append("  %-30s %-24s %8d %10.1f %10.1f %10.1f %6.1f%%" % (
            n["name"], n["type"], n["calls"], n["mean_us"], n["p99_us"], n["max_us"],
            100.0 * n["calls"] * n["mean_us"] / total))
    return "\n".join(lines)


def throughput(args, exe, report):
    results = []
    for graph in args.graphs:
        runs = []
        for k in range(args.repeat):
            d = tempfile.mkdtemp(prefix="roadwork_e2e_")
            try:
                runs.append(run_once(exe, graph, sets(args), d))
            finally:
                shutil.rmtree(d, ignore_errors=True)
        runs.sort(key=lambda s: s["frames_per_s"])
        med = runs[len(runs) // 2]
        fps = [s["frames_per_s"] for s in runs]
        per_cpu = [s["frames"] / s["cpu_s"] for s in runs if s["cpu_s"] > 0]
        per_pipeline = [s["frames"] / s["pipeline_s"] for s in runs if s["pipeline_s"] > 0]
        res = {"graph": graph, "repeat": args.repeat, "frames": med["frames"], "sim_s": med["sim_s"],
               "median_frames_per_s": statistics.median(fps), "min_frames_per_s": min(fps),
               "max_frames_per_s": max(fps), "median_wall_s": statistics.median(s["wall_s"] for s in runs),
               "median_cpu_s": statistics.median(s["cpu_s"] for s in runs),
               "median_frames_per_cpu_s": statistics.median(per_cpu) if per_cpu else None,
               "median_pipeline_frames_per_s": statistics.median(per_pipeline) if per_pipeline else None,
               "median_sources_s": statistics.median(s["sources_s"] for s in runs),
               "realtime_factor": med["sim_s"] / med["wall_s"] if med["wall_s"] > 0 else None,
               "load_average": os.getloadavg()[0],
               "nodes": med["nodes"]}
        results.append(res)
        print("%s: %.1f frames/s median of %d (min %.1f, max %.1f); %d frames, %.1f s sensor time in %.2f s wall "
              "(%.1fx real time)" % (graph, res["median_frames_per_s"], args.repeat, res["min_frames_per_s"],
                                     res["max_frames_per_s"], res["frames"], res["sim_s"], res["median_wall_s"],
                                     res["realtime_factor"] or 0.0))
        print("  %.2f s CPU: %.1f frames per CPU second; without the sources' %.2f s (simulator, rendering): "
              "%.1f frames/s; load average %.1f" % (res["median_cpu_s"], res["median_frames_per_cpu_s"] or 0.0,
                                                    res["median_sources_s"], res["median_pipeline_frames_per_s"] or 0.0,
                                                    res["load_average"]))
        print(latency_table(med))
        print()
    report["throughput"] = results


PROGRESS = re.compile(r"([0-9.]+) s sensor time")


def read_status(pid):
    out = {}
    try:
        with open("/proc/%d/status" % pid) as f:
            for line in f:
                if line.startswith(("VmRSS:", "VmHWM:")):
                    k, v = line.split(":", 1)
                    out[k] = int(v.split()[0])  # kB
    except OSError:
        pass
    return out


def memory(args, exe, report):
    if not args.scenario:
        sys.exit("bench_e2e memory: --scenario LONG.yaml is required")
    d = tempfile.mkdtemp(prefix="roadwork_mem_")
    cmd = [exe, "run", args.graph, "--out", d, "--set", "%s=%s" % (args.scenario_param, os.path.abspath(args.scenario))]
    cmd += sets(args)
    samples = []  # (sensor_s, VmHWM kB, VmRSS kB)
    t0 = time.time()
    proc = subprocess.Popen(cmd, stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True)
    tail = []

    def reader():
        # Non-tty progress lines come every 10 s of wall time.
        for line in proc.stderr:
            tail.append(line)
            del tail[:-20]
            m = PROGRESS.search(line)
            if m:
                st = read_status(proc.pid)
                if st:
                    samples.append((float(m.group(1)), st.get("VmHWM", 0), st.get("VmRSS", 0)))

    th = threading.Thread(target=reader, daemon=True)
    th.start()
    _, status, usage = os.wait4(proc.pid, 0)
    th.join(timeout=5)
    wall = time.time() - t0
    code = os.waitstatus_to_exitcode(status)
    try:
        with open(os.path.join(d, "stats.json")) as f:
            stats = json.load(f)
    except OSError:
        stats = {}
    shutil.rmtree(d, ignore_errors=True)
    if code != 0:
        sys.exit("bench_e2e: %s failed (exit %d):\n%s" % (" ".join(cmd), code, "".join(tail)))
    final_kb = usage.ru_maxrss
    sim_s = stats.get("sim_s", samples[-1][0] if samples else 0.0)
    at = [s for s in samples if s[0] >= args.check_at_s]
    early_kb = at[0][1] if at else None
    ratio = final_kb / early_kb if early_kb else None
    res = {"graph": args.graph, "scenario": args.scenario, "sim_s": sim_s, "wall_s": wall,
           "check_at_s": args.check_at_s, "peak_rss_at_check_kb": early_kb, "peak_rss_end_kb": final_kb,
           "ratio": ratio, "flat": ratio is not None and ratio <= 1.10, "samples": samples}
    report["memory"] = res
    print("memory: %s on %s, %.0f s sensor time (%.2f h) in %.0f s wall" % (args.graph, args.scenario, sim_s,
                                                                           sim_s / 3600, wall))
    step = max(1, len(samples) // 12)
    for s in samples[::step]:
        print("  t=%7.0f s  peak RSS %7.1f MiB  RSS %7.1f MiB" % (s[0], s[1] / 1024, s[2] / 1024))
    if early_kb:
        print("peak RSS after %.0f min: %.1f MiB; at the end (%.1f h): %.1f MiB; growth %+.1f MiB, ratio %.3f -> %s" % (
            args.check_at_s / 60, early_kb / 1024, sim_s / 3600, final_kb / 1024, (final_kb - early_kb) / 1024, ratio,
            "flat (within 10 %)" if res["flat"] else "GROWS by more than 10 %"))
    else:
        print("peak RSS at the end: %.1f MiB (drive shorter than %.0f s, no early sample)" % (final_kb / 1024,
                                                                                           args.check_at_s))
    if sim_s < 7200:
        print("note: the drive covered %.2f h of sensor time, less than the 2 h the target asks for" % (sim_s / 3600))


def main(argv):
    p = argparse.ArgumentParser(prog="bench_e2e", description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__.split("\n\n", 1)[1])
    p.add_argument("what", choices=["throughput", "memory", "all"])
    p.add_argument("--bin", default=None, help="folder of the roadwork executable (default: this script's)")
    p.add_argument("--graphs", nargs="+", default=["graphs/sim_demo.yaml", "graphs/sim_oracle.yaml"])
    p.add_argument("--repeat", type=int, default=3, help="runs per graph for the median (default 3)")
    p.add_argument("--graph", default="graphs/sim_oracle.yaml", help="graph of the memory run")
    p.add_argument("--scenario", default=None, help="long scenario of the memory run")
    p.add_argument("--scenario-param", default="scenario", help="graph parameter naming the scenario")
    p.add_argument("--check-at-s", type=float, default=600.0, help="sensor time of the early sample (default 600)")
    p.add_argument("--set", action="append", default=[], metavar="K=V", help="extra --set for every run")
    p.add_argument("--json", default=None, help="also write the figures to this file")
    args = p.parse_args(argv)
    exe = roadwork_bin(args)
    report = {}
    if args.what in ("throughput", "all"):
        throughput(args, exe, report)
    if args.what in ("memory", "all"):
        memory(args, exe, report)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(report, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
