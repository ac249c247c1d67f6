#!/usr/bin/env python3
"""The wrinkle series of docs/validation.md ("Wrinkles", seed §5.4.4, Eq. 5.28): a spherical
capsule (generalized Hooke, Ca_s = 0.1, shear) with a membrane wall and with shell walls of
thickness alpha, each a real `capsim run` (study.py's runner), analysed by
`capsim analyze wrinkles DIR --time T --json` at the seed's averaging instants. Writes
bench/results/wrinkles-sN.csv: one row per run and instant, then one `mean` row per run
(mean ± standard deviation over the instants, as the tables of docs/validation.md give them).

  bench/coupled/wrinkles.py --subdivisions 4 --t-end 5 --times 3 3.5 4 4.5
  bench/coupled/wrinkles.py --subdivisions 5 --t-end 4 --times 3 3.5 4 --walls membrane shell-0.01 shell-0.005
Options: --bin build/bin --out DIR (run folders) --results bench/results --threads N --reuse.

Or analyse run folders made elsewhere (the points of scenes/study_wrinkles.toml, a resumed
bench/checkpoints/ run), each at the --times it has reached, into RESULTS/wrinkles-study.csv
with the flow and Ca_s of each run's scene.toml (what `capsim identify` reads with the rest;
--name another file name):
  bench/coupled/wrinkles.py --from-runs sweeps/study-wrinkles/runs/* --times 3 3.5 4 4.5 5
(--mean-from 3: the mean row over the seed's window only, while the earlier instants stay as rows.)
"""
import argparse, json, math, os, re, subprocess, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from study import ROOT, run, run_folder, write_csv  # noqa: E402

# Each wall of the series: its name and the scene keys that select it (the base keys below).
WALLS = {
    "membrane": ["wall.model=membrane"],
    "shell-0.005": ["wall.model=shell", "wall.thickness=0.005"],
    "shell-0.01": ["wall.model=shell", "wall.thickness=0.01"],
    "shell-0.01-dt0.025": ["wall.model=shell", "wall.thickness=0.01", "output.every=0.025"],
    "shell-0.02": ["wall.model=shell", "wall.thickness=0.02"],
    "shell-0.05": ["wall.model=shell", "wall.thickness=0.05"],
    "shell-0.01-neo-hookean": ["wall.model=shell", "wall.thickness=0.01", "wall.law=neo-hookean"],
}
BASE = ["wall.law=hooke", "flow.capillary=0.1", "output.vtk_every=0.5", "time.tolerance=1e-4"]


def analyse(args, out, t):
    cmd = [os.path.join(args.bin, "capsim"), "analyze", "wrinkles", out, "--time", "%g" % t, "--json"]
    p = subprocess.run(cmd, capture_output=True, text=True, check=True)
    return json.loads(p.stdout)


def mean_sd(values):
    v = [x for x in values if not math.isnan(x)]
    if not v:
        return float("nan"), float("nan")
    m = sum(v) / len(v)
    return m, math.sqrt(sum((x - m) ** 2 for x in v) / len(v))


def nan_unless(w, key):
    return w[key] if w["wrinkled"] else float("nan")


def one_wall(args, name):
    sets = BASE + ["mesh.subdivisions=%d" % args.subdivisions, "time.t_end=%g" % args.t_end] + WALLS[name]
    out = os.path.join(args.out, "s%d-%s" % (args.subdivisions, name))
    if args.reuse and os.path.exists(os.path.join(out, "summary.json")):
        summary = dict(run_folder(out)[1], _seconds=float("nan"))
    else:
        summary, out = run(args, os.path.basename(out), sets)
    if summary.get("status") != "completed":
        raise SystemExit("%s: run %s: %s" % (name, summary.get("status"), summary.get("message", "")))
    rows = []
    for t in args.times:
        w = analyse(args, out, t)
        rows.append({"wall": name, "subdivisions": args.subdivisions, "time": w["time"], "wrinkled": int(w["wrinkled"]),
                     "lambda_e": nan_unless(w, "lambda_e"), "lambda_e_sd": 0.0,
                     "lambda_e_spectral": w["lambda_w_spectral"] * math.cos(math.radians(w["theta_deg"])),
                     "lambda_e_spectral_sd": 0.0, "amplitude": w["amplitude"], "max_abs_residual": w["max_abs_residual"],
                     "theta_deg": w["theta_deg"], "dx": w["dx"], "wall_seconds": summary["_seconds"],
                     "evaluations": summary.get("fluid_evaluations", float("nan")),
                     "eq_5_28": 2.5 * math.sqrt(float(name.split("-")[1])) if name.startswith("shell") else 0.0})
    return rows + [summary_row(rows)]


def summary_row(rows):
    """Mean ± standard deviation over the instants (the wrinkled ones for lambda_e)."""
    m = dict(rows[0], time="mean", wrinkled=sum(r["wrinkled"] for r in rows))
    for key in ("lambda_e", "lambda_e_spectral"):
        m[key], m[key + "_sd"] = mean_sd([r[key] for r in rows])
    if "lambda_e_central" in m:
        m["lambda_e_central"] = mean_sd([r["lambda_e_central"] for r in rows])[0]
    for key in ("amplitude", "max_abs_residual", "theta_deg"):
        m[key] = mean_sd([r[key] for r in rows])[0]
    return m


def snapshots_until(out):
    """The time of the last VTK snapshot listed in the run's capsule.pvd (-inf if none): what the
    analysis can read, also while the run goes on (summary.json is written at its end)."""
    try:
        with open(os.path.join(out, "capsule.pvd")) as f:
            listed = re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', f.read())
    except OSError:
        return -math.inf
    return max((float(t) for t, name in listed if os.path.exists(os.path.join(out, name))), default=-math.inf)


def from_runs(args):
    """Rows of finished or partial run folders, at the --times each has reached."""
    rows = []
    for out in args.from_runs:
        scene, summary = run_folder(out)
        wall = scene["wall"]
        name = "shell-%g" % wall["thickness"] if wall["model"] == "shell" else "membrane"
        if wall["law"] != "hooke":
            name += "-" + wall["law"]
        if wall.get("wrinkling", "none") != "none":
            name += "-" + wall["wrinkling"]
        run = []
        for t in [t for t in args.times if t <= snapshots_until(out) + 1e-9]:
            w = analyse(args, out, t)
            run.append({"wall": name, "subdivisions": scene["mesh"]["subdivisions"], "flow": scene["flow"]["kind"],
                        "capillary": scene["flow"]["capillary"], "time": w["time"], "wrinkled": int(w["wrinkled"]),
                        "lambda_e": nan_unless(w, "lambda_e"), "lambda_e_sd": 0.0,
                        "lambda_e_spectral": w["lambda_w_spectral"] * math.cos(math.radians(w["theta_deg"])),
                        "lambda_e_spectral_sd": 0.0, "lambda_e_central": nan_unless(w, "lambda_e_central"),
                        "amplitude": w["amplitude"], "max_abs_residual": w["max_abs_residual"], "theta_deg": w["theta_deg"], "dx": w["dx"],
                        "wall_seconds": summary.get("wall_time_s", float("nan")),
                        "evaluations": summary.get("fluid_evaluations", float("nan")),
                        "eq_5_28": 2.5 * math.sqrt(wall["thickness"]) if wall["model"] == "shell" else 0.0,
                        "run": os.path.basename(os.path.normpath(out))})
        window = [r for r in run if r["time"] >= args.mean_from - 1e-9]
        rows += run + ([dict(summary_row(window), run=run[0]["run"])] if window else [])
        print("%s: %d instants (snapshots to t = %g)" % (out, len(run), snapshots_until(out)), flush=True)
    if rows:
        write_csv(os.path.join(args.results, args.name), rows)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "bin"))
    ap.add_argument("--out", default="/tmp/capsim-wrinkles")
    ap.add_argument("--results", default=os.path.join(ROOT, "bench", "results"))
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--subdivisions", type=int, default=4)
    ap.add_argument("--t-end", type=float, default=5.0)
    ap.add_argument("--times", type=float, nargs="+", default=[3.0, 3.5, 4.0, 4.5])
    ap.add_argument("--walls", nargs="+", default=list(WALLS), choices=list(WALLS))
    ap.add_argument("--set", action="append", help="extra scene key=value for every run")
    ap.add_argument("--reuse", action="store_true", help="analyse finished run folders again instead of rerunning")
    ap.add_argument("--from-runs", nargs="+", help="analyse these run folders instead of running (see above)")
    ap.add_argument("--name", default="wrinkles-study.csv", help="with --from-runs: the CSV's name under --results")
    ap.add_argument("--mean-from", type=float, default=-math.inf,
                    help="with --from-runs: the mean row over the instants from this time on (the seed's window: 3)")
    args = ap.parse_args()
    if args.from_runs:
        return from_runs(args)
    rows = []
    for name in args.walls:
        rows += one_wall(args, name)
        print("%s: done (%s)" % (name, rows[-1]["wall_seconds"]), flush=True)
    write_csv(os.path.join(args.results, "wrinkles-s%d.csv" % args.subdivisions), rows)


if __name__ == "__main__":
    main()
