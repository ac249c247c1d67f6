#!/usr/bin/env python3
"""Long runs of docs/performance.md ("Time tolerance tied to the mesh", "One γ̇t = 500 run at 2562
nodes"): the equilibrium ζ and E of a finished run, and the cost of a timed one.

  bench/coupled/long_run.py collect RUN_DIR... --csv bench/results/tolerance-equilibrium.csv
      one row per finished run folder: mesh, tolerance, steps, evaluations, the seconds of
      summary.json, this build's motion analysis (period, ζ and E means over its window W), the
      means of ζ and E over γ̇t 100-200, 200-300 and 400-500 of timeseries.csv (empty where the
      run stopped before) and ζ(20), a transient value
  bench/coupled/long_run.py timed --csv bench/results/long-run-s4.csv RUN_DIR -- capsim run ...
      runs the command (its --out must be RUN_DIR), samples /proc/loadavg every 10 s, and writes
      the row of `collect` plus the wall time, the CPU seconds of the command and everything it
      waited for (getrusage of the children), and the load average before, during and after
The command goes into the CSV's first line ("# command: ..."); collect takes it from --command and
further comment lines from --note.
"""
import argparse
import csv
import json
import os
import resource
import subprocess
import sys
import threading
import time

FIELDS = ["subdivisions", "element", "nodes", "tolerance", "t_end", "steps", "fluid_evaluations", "rejected_steps",
          "wall_time_s", "fluid_compute_s", "wall_compute_s", "regime", "period", "zeta_mean_deg_W",
          "energy_mean_W", "tau_zeta", "zeta_20", "energy_100_200", "zeta_100_200", "energy_200_300", "zeta_200_300",
          "energy_400_500", "zeta_400_500"]
WINDOWS = [(100, 200), (200, 300), (400, 500)]
TIMED = ["elapsed_s", "cpu_user_s", "cpu_sys_s", "load_before", "load_min", "load_mean", "load_max", "load_after"]


def scene_value(run_dir, section, key):
    """A key of the run's resolved scene.toml (flat [section] key = value lines)."""
    current = None
    with open(os.path.join(run_dir, "scene.toml")) as f:
        for line in f:
            line = line.split("#", 1)[0].strip()
            if line.startswith("["):
                current = line.strip("[]")
            elif "=" in line and current == section:
                k, v = (s.strip() for s in line.split("=", 1))
                if k == key:
                    return v.strip('"')
    return ""


def run_row(run_dir):
    with open(os.path.join(run_dir, "summary.json")) as f:
        s = json.load(f)
    with open(os.path.join(run_dir, "timeseries.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    t_end = float(rows[-1]["t"])

    def mean(key, a, b):
        if t_end < b - 1e-9:
            return ""
        sel = [float(r[key]) for r in rows if a - 1e-9 <= float(r["t"]) <= b + 1e-9]
        return "%.7g" % (sum(sel) / len(sel))

    z20 = [r["zeta_deg"] for r in rows if abs(float(r["t"]) - 20) < 1e-9]
    tolerance = scene_value(run_dir, "time", "tolerance")
    if float(tolerance or 0) == 0:  # tied to the mesh: the value the run's log names
        with open(os.path.join(run_dir, "capsim.log")) as f:
            for line in f:
                if "time.tolerance = 0:" in line:
                    tolerance = line.split("time.tolerance = 0:")[1].split(",")[0].strip() + " (0: tied to the mesh)"
    return {
        "subdivisions": scene_value(run_dir, "mesh", "subdivisions"), "element": scene_value(run_dir, "mesh", "element"),
        "nodes": s["nodes"], "tolerance": tolerance, "t_end": t_end, "steps": s["steps"],
        "fluid_evaluations": s["fluid_evaluations"], "rejected_steps": s["rejected_steps"],
        "wall_time_s": round(s["wall_time_s"], 1), "fluid_compute_s": round(s["timing"]["fluid_compute_s"], 1),
        "wall_compute_s": round(s["timing"]["wall_compute_s"], 1), "regime": s["regime"],
        "period": "%.4f" % s["period"] if s["period"] else "", "zeta_mean_deg_W": "%.4g" % s["zeta_mean_deg"],
        "energy_mean_W": "%.6f" % s["energy_mean"], "tau_zeta": "%.2f" % s["tau_zeta"] if s["tau_zeta"] else "",
        "zeta_20": "%.5f" % float(z20[0]) if z20 else "",
    } | {"%s_%d_%d" % (name, a, b): mean(key, a, b) for a, b in WINDOWS
         for name, key in (("energy", "energy"), ("zeta", "zeta_deg"))}


def write(path, command, header, rows, notes=()):
    with open(path, "w", newline="") as f:
        f.write("# command: " + command + "\n")
        for note in notes:
            f.write("# " + note + "\n")
        w = csv.DictWriter(f, fieldnames=header, lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    print(path)


def loadavg():
    with open("/proc/loadavg") as f:
        return float(f.read().split()[0])


def timed(args):
    samples, stop = [], threading.Event()

    def sample():
        while not stop.wait(10.0):
            samples.append(loadavg())

    before = loadavg()
    sampler = threading.Thread(target=sample, daemon=True)
    sampler.start()
    t0 = time.monotonic()
    rc = subprocess.run(args.command).returncode
    elapsed = time.monotonic() - t0
    stop.set()
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    if rc != 0:
        sys.exit("command failed with exit status %d" % rc)
    samples = samples or [before]
    row = run_row(args.run_dir)
    row.update({"elapsed_s": round(elapsed, 1), "cpu_user_s": round(usage.ru_utime, 1),
                "cpu_sys_s": round(usage.ru_stime, 1), "load_before": before, "load_min": min(samples),
                "load_mean": round(sum(samples) / len(samples), 2), "load_max": max(samples), "load_after": loadavg()})
    write(args.csv, " ".join(args.command), FIELDS + TIMED, [row])


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="what", required=True)
    c = sub.add_parser("collect")
    c.add_argument("run_dirs", nargs="+")
    c.add_argument("--csv", required=True)
    c.add_argument("--command", required=True, help="the command that made the runs (the CSV's first line)")
    c.add_argument("--note", action="append", default=[], help="a further comment line (repeatable)")
    t = sub.add_parser("timed")
    t.add_argument("--csv", required=True)
    t.add_argument("run_dir", help="the command's --out (options before it: the rest is the command)")
    t.add_argument("command", nargs=argparse.REMAINDER)
    args = p.parse_args()
    if args.what == "collect":
        write(args.csv, args.command, FIELDS, [run_row(d) for d in args.run_dirs], args.note)
    else:
        if args.command and args.command[0] == "--":
            args.command = args.command[1:]
        timed(args)


if __name__ == "__main__":
    main()
