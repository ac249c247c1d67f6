#!/usr/bin/env python3
"""The runs behind docs/validation.md's "Membranes under compression" (wall.wrinkling):

  bench/coupled/tension_field.py uniaxial   # bench/results/tension-field-uniaxial.csv
      a neo-Hookean sphere, lambda = 1, in uniaxial extension (flow.kind = "linear", gradient
      diag(1, -1/2, -1/2)) at Ca_s = 0.1 to t = 8 on P1 s = 2, 3, 4, plain ("none") and
      "tension-field": the last row of each run (L1..L3, D13, the axisymmetry defect
      (L2 - L3)/(L2 + L3), tension_min, the compressed and wrinkled area fractions, the drift of L1
      over the last 2 time units), its status, seconds and command, then the observed order of
      L1(s) and D13(s) from the three meshes.
  bench/coupled/tension_field.py uniaxial --element p2 --subdivisions 1 2 3
      # bench/results/tension-field-uniaxial-p2.csv: the same on P2 (curved 6-node) elements
  bench/coupled/tension_field.py rows RUN_DIR...   # bench/results/NAME.csv per run (NAME: its folder's)
      the rows `fold` writes (every time unit, the last one with status, message, time,
      evaluations, regime and the motion summary) of runs made elsewhere, their command read
      from RUN_DIR/command.txt
  bench/coupled/tension_field.py compare RUN_DIR... [--name tension-field-shell-s5.csv]
      the steady state of finished runs side by side (shells of several alpha, the plain and the
      tension-field membrane on one mesh): Dxy, theta, L1..L3, tension_min (summary.json's
      means over the last time unit), the drift of Dxy over the last time unit, the compressed
      and wrinkled area fractions of the last row, steps, evaluations and wall time.
  bench/coupled/tension_field.py fold [--wrinkling W] [--set KEY=VALUE ...] [--tag TAG]
      # bench/results/c3sk-fold-W[-TAG].csv
      the C3SK point that folds with the defaults (prolate a/b = 3, Skalak C = 1, zeta0 = 45 deg,
      Ca_s = 1.3, P1 s = 3; issue "phase diagrams": folds at gamma_dot t = 27.4) with
      wall.wrinkling = W (default "tension-field") to --t-end: its rows every 1 time unit, the
      last row, the status, message, time and evaluations of the run.

Every run is a real `capsim run scenes/default.toml` (study.py's runner, one thread), meant to run
under nice on a shared machine. Options: --bin build/bin --out DIR (run folders) --results DIR.
"""
import argparse, math, os, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from study import ROOT, run, run_folder, timeseries, write_csv  # noqa: E402

UNIAXIAL = ["flow.kind=linear", "flow.gradient=[1,0,0,0,-0.5,0,0,0,-0.5]", "flow.capillary=0.1",
            "time.t_end=8", "output.every=0.5"]
C3SK = ["capsule.shape=spheroid", "capsule.aspect_ratio=3", "capsule.orientation_deg=45", "wall.law=skalak",
        "wall.skalak_c=1", "flow.capillary=1.3", "mesh.subdivisions=3", "mesh.element=p1", "output.every=0.5"]
COLS = ["t", "L1", "L2", "L3", "D13", "tension_min", "tension_max", "compressed_area_fraction",
        "wrinkled_area_fraction", "zeta_deg", "xi_deg", "energy", "volume_error"]


def order(h, f):
    """Observed order from three values at refinement ratio 2 (None where not monotone)."""
    d1, d2 = f[0] - f[1], f[1] - f[2]
    return math.log2(d1 / d2) if d1 * d2 > 0 else None


def cmd_uniaxial(args):
    rows = []
    tag = "" if args.element == "p1" else "-" + args.element
    for wr in args.wrinklings:
        for s in args.subdivisions:
            name = "uniaxial-%s%s-s%d" % (wr, tag, s)
            summary, out = run(args, name, UNIAXIAL + ["mesh.subdivisions=%d" % s, "mesh.element=" + args.element,
                                                       "wall.wrinkling=" + wr])
            print(name, summary["status"], "%.1f s" % summary["_seconds"], summary["_cmd"], flush=True)
            ts = timeseries(out)
            last = ts[-1]
            before = [r for r in ts if r["t"] <= last["t"] - 2 + 1e-9][-1]
            rows.append({"case": name, "wrinkling": wr, "s": s, "status": summary["status"],
                         **{k: "%.9g" % last[k] for k in COLS},
                         "axisymmetry_defect": "%.3e" % ((last["L2"] - last["L3"]) / (last["L2"] + last["L3"])),
                         "L1_drift_last_2": "%.3e" % (last["L1"] - before["L1"]),
                         "seconds": "%.1f" % summary["_seconds"], "command": summary["_cmd"]})
    for wr in args.wrinklings:
        mine = [r for r in rows if r["wrinkling"] == wr]
        for key in ("L1", "D13"):
            p = order(None, [float(r[key]) for r in mine[-3:]]) if len(mine) >= 3 else None
            print("%s: observed order of %s from the last three meshes: %s" % (wr, key, "n/a" if p is None else "%.2f" % p))
    write_csv(os.path.join(args.results, "tension-field-uniaxial%s.csv" % tag), rows)


def cmd_fold(args):
    name = "c3sk-fold-%s%s" % (args.wrinkling, "-" + args.tag if args.tag else "")
    summary, out = run(args, name, C3SK + ["time.t_end=%g" % args.t_end, "wall.wrinkling=" + args.wrinkling])
    print(name, summary["status"], summary.get("message", ""), "%.1f s" % summary["_seconds"], summary["_cmd"])
    write_rows(args, name, summary, out)


def cmd_rows(args):
    """The rows every time unit and the end of a run made elsewhere (its own folder and command)."""
    for out in args.runs:
        summary = run_folder(out)[1]
        with open(os.path.join(out, "command.txt")) as f:
            summary["_cmd"] = f.read().strip()
        summary["_seconds"] = summary["wall_time_s"]
        write_rows(args, os.path.basename(os.path.normpath(out)), summary, out)


def write_rows(args, name, summary, out):
    ts = timeseries(out)
    keep = [r for r in ts if abs(r["t"] - round(r["t"])) < 1e-9]
    if keep[-1] is not ts[-1]:
        keep.append(ts[-1])
    rows = [{k: "%.9g" % r[k] for k in COLS} for r in keep]
    for r in rows:
        r["status"] = r["message"] = ""
    rows[-1].update(status=summary["status"], message=summary.get("message", "")[-160:],
                    seconds="%.1f" % summary["_seconds"], fluid_evaluations=summary.get("fluid_evaluations"),
                    command=summary["_cmd"])
    for r in rows[:-1]:
        r.update(seconds="", fluid_evaluations="", command="")
    for key in ("regime", "regime_reason", "period", "zeta_max_deg", "zeta_mean_deg", "xi_mean_deg", "energy_mean"):
        rows[-1][key] = summary.get(key, "")
    for r in rows[:-1]:
        r.update({key: "" for key in rows[-1] if key not in r})
    write_csv(os.path.join(args.results, name + ".csv"), rows)
    print("status %s at t = %s, %.1f s, fluid evaluations %s, regime %s" %
          (summary["status"], summary.get("t"), summary["_seconds"], summary.get("fluid_evaluations"),
           summary.get("regime")))


def cmd_compare(args):
    """Steady state of finished run folders side by side (the shell at several alpha against the
    plain and the tension-field membrane on one mesh): one row each, read from its scene.toml,
    summary.json ("steady": the means over its last time unit) and timeseries.csv."""
    rows = []
    for out in args.runs:
        scene, summary = run_folder(out)
        wall, ts = scene["wall"], timeseries(out)
        last = ts[-1]
        before = [r for r in ts if r["t"] <= last["t"] - 1 + 1e-9][-1]
        st = summary["steady"]
        rows.append({"run": os.path.basename(os.path.normpath(out)), "model": wall["model"], "law": wall["law"],
                     "thickness": wall["thickness"] if wall["model"] == "shell" else 0.0,
                     "wrinkling": wall.get("wrinkling", "none") if wall["model"] == "membrane" else "",
                     "subdivisions": scene["mesh"]["subdivisions"], "element": scene["mesh"]["element"],
                     "flow": scene["flow"]["kind"], "capillary": scene["flow"]["capillary"], "status": summary["status"],
                     "t": summary["t"], "steady_window": summary.get("steady_window"),
                     **{k: "%.9g" % st[k] for k in ("Dxy", "theta_deg", "L1", "L2", "L3", "tension_min")},
                     "Dxy_drift_last_1": "%.3e" % (last["Dxy"] - before["Dxy"]),
                     "compressed_area_fraction": "%.4g" % last["compressed_area_fraction"],
                     "wrinkled_area_fraction": "%.4g" % last["wrinkled_area_fraction"],
                     "steps": summary["steps"], "fluid_evaluations": summary["fluid_evaluations"],
                     "wall_time_s": "%.1f" % summary["wall_time_s"]})
        print(rows[-1], flush=True)
    write_csv(os.path.join(args.results, args.name), rows)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("what", choices=["uniaxial", "fold", "compare", "rows"])
    p.add_argument("runs", nargs="*", help="compare, rows: finished run folders")
    p.add_argument("--name", default="tension-field-shell-s5.csv", help="compare: the CSV's name under --results")
    p.add_argument("--bin", default=os.path.join(ROOT, "build", "bin"))
    p.add_argument("--out", default="/tmp/capsim-tension-field")
    p.add_argument("--results", default=os.path.join(ROOT, "bench", "results"))
    p.add_argument("--t-end", type=float, default=60.0)
    p.add_argument("--wrinkling", default="tension-field")
    p.add_argument("--set", action="append", default=[], help="more scene keys (fold)")
    p.add_argument("--tag", default="")
    p.add_argument("--element", default="p1", choices=["p1", "p2"], help="uniaxial: the element order")
    p.add_argument("--subdivisions", type=int, nargs="+", default=[2, 3, 4], help="uniaxial: the meshes")
    p.add_argument("--wrinklings", nargs="+", default=["tension-field", "none"], choices=["tension-field", "none"],
                   help="uniaxial: the walls")
    args = p.parse_args()
    args.threads = 1
    {"uniaxial": cmd_uniaxial, "fold": cmd_fold, "compare": cmd_compare, "rows": cmd_rows}[args.what](args)


if __name__ == "__main__":
    main()
