#!/usr/bin/env python3
"""Large-deformation study (docs/validation.md, "Large deformation"): the NH sphere
in shear, lambda = 1, measured as other codes measure it, with each numerical lever switched, over
Ca_s, in the small-Ca_s limit, and an energy balance. Every run is a real `capsim run`
(study.py's runner, one thread per server); each subcommand writes bench/results/large-NAME.csv.

  bench/coupled/large_deformation.py levers --subdivisions 3 4 --t-end 10
  bench/coupled/large_deformation.py ca --ca 0.0375 0.075 0.15 0.3 0.6 --subdivisions 3 --t-end 8
  bench/coupled/large_deformation.py small --ca 0.01 0.02 --subdivisions 3 4
  bench/coupled/large_deformation.py power --subdivisions 2 --t-end 2 --dt 0.002
  bench/coupled/large_deformation.py references --data CHECKOUT/basilisk-wiki/sandbox/huet/tests/lagrangian_caps/data/nh_shear_3d
Options: --bin build/bin --out DIR (run folders; CSVs go to --results) --threads N --set k=v.
"""
import argparse, math, os, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from study import ROOT, run, table, timeseries, write_csv  # noqa: E402

# The numerical levers: each is the default scene plus these settings.
LEVERS = {
    "default": [],
    "no-volume-correction": ["time.volume_correction=false"],
    "consistent-mass": ["wall.mass_matrix=consistent"],
    "flat-geometry": ["solvers.fluid_geometry=flat"],
    "flat-measure": ["output.shape_measure=flat"],
    "full-quadrature": ["solvers.fluid_quadrature=full"],
    "rk2-dt0.002": ["time.integrator=rk2", "time.dt=0.002", "time.on_failure=stop"],
    "p2": ["mesh.element=p2"],
    # The seed's discretisation (flat facets, 12-point rule everywhere, consistent mass, flat measure).
    "thesis": ["solvers.fluid_geometry=flat", "solvers.fluid_quadrature=full", "wall.mass_matrix=consistent",
               "output.shape_measure=flat"],
}


def late_mean(ts, col, t0, t1):
    v = [r[col] for r in ts if t0 - 1e-9 <= r["t"] <= t1 + 1e-9]
    return sum(v) / len(v) if v else float("nan")


def at(ts, col, t):
    return min(ts, key=lambda r: abs(r["t"] - t))[col] if ts else float("nan")


def describe(ts, t_end):
    """Steady values (mean over the last time unit), the peak of D_r and the values at γ̇t = 8."""
    w0 = t_end - 1.0
    peak = max(ts, key=lambda r: r["D_r"]) if ts else {"D_r": float("nan"), "t": float("nan")}
    out = {k: late_mean(ts, k, w0, t_end) for k in ("Dxy", "theta_deg", "D_r", "D_section", "r_max", "r_min",
                                                      "L1", "L2", "L3", "area_ratio_max", "volume_error")}
    out.update({"D_r_peak": peak["D_r"], "t_peak": peak["t"], "D_r_t8": at(ts, "D_r", 8.0), "Dxy_t8": at(ts, "Dxy", 8.0),
                "area_t_end/area0": ts[-1]["area"] / ts[0]["area"] if ts else float("nan")})
    late = [r for r in ts if r["t"] >= 0.8 * t_end]  # drift of Dxy over the last 20 %: ~0 when steady
    out["dDxy/dt_late"] = (late[-1]["Dxy"] - late[0]["Dxy"]) / (late[-1]["t"] - late[0]["t"]) if len(late) > 1 else float("nan")
    out["Dxy_max_late-min_late"] = max(r["Dxy"] for r in late) - min(r["Dxy"] for r in late) if late else float("nan")
    return out


def one(args, name, sets, extra):
    out = os.path.join(args.out, name)
    if args.reuse and os.path.exists(os.path.join(out, "summary.json")):  # re-tabulate a finished run
        import json
        with open(os.path.join(out, "summary.json")) as f:
            s = json.load(f)
        cmd = [os.path.join(args.bin, "capsim"), "run", os.path.join(ROOT, "scenes", "default.toml"), "--out", out, "--quiet"]
        for x in list(args.set or []) + ["solvers.threads=%d" % args.threads] + sets:
            cmd += ["--set", x]
        s["_seconds"], s["_cmd"] = s.get("wall_time_s", float("nan")), " ".join(cmd)
    else:
        s, out = run(args, name, sets)
    ts = timeseries(out) if os.path.exists(os.path.join(out, "timeseries.csv")) else []
    row = dict(extra)
    row.update(describe(ts, ts[-1]["t"] if ts else 0.0))
    row.update({"status": s["status"][:40], "steps": s.get("steps", 0), "wall_s": round(s["_seconds"], 1), "cmd": s["_cmd"].replace(ROOT + "/", "")})
    print(row, file=sys.stderr)
    return row, ts


def cmd_levers(args):
    rows = []
    names = args.levers or list(LEVERS)
    for sub in args.subdivisions:
        for lever in names:
            sets = ["mesh.subdivisions=%d" % sub, "time.t_end=%g" % args.t_end] + LEVERS[lever]
            row, _ = one(args, "levers-%s-s%d" % (lever, sub), sets, {"lever": lever, "s": sub})
            rows.append(row)
    write_csv(os.path.join(args.results, "large-levers%s.csv" % args.suffix), rows)
    table(rows, ["lever", "s", "Dxy", "D_r", "D_section", "r_max", "r_min", "theta_deg", "D_r_peak", "t_peak", "D_r_t8", "area_ratio_max", "wall_s", "status"])


def interpolate(ts, col, t):
    for a, b in zip(ts, ts[1:]):
        if a["t"] <= t <= b["t"]:
            return a[col] + (b[col] - a[col]) * (t - a["t"]) / (b["t"] - a["t"])
    return float("nan")


def cmd_ca(args):
    rows, versus = [], []
    refs = []
    if args.data:  # published curves at Ca_E = Ca_s/3: compare at the reference's last time ≤ 8
        for name in sorted(os.listdir(args.data)):
            base = name.rsplit(".", 1)[0]
            if name.endswith((".csv", ".txt")) and "ca" in base:
                pts = [p for p in read_curve(os.path.join(args.data, name)) if p[0] <= 8.0 + 1e-9]
                refs.append((base, 3 * float(base.split("ca")[-1].lstrip("_")), pts[-1]))
            elif name == "output.txt":
                pts = [p for p in read_curve(os.path.join(args.data, name)) if p[0] <= 8.0 + 1e-9]
                refs.append((base, 0.6, pts[-1]))
    for sub in args.subdivisions:
        for ca in args.ca:
            sets = ["mesh.subdivisions=%d" % sub, "flow.capillary=%g" % ca, "time.t_end=%g" % args.t_end]
            row, ts = one(args, "ca-%g-s%d" % (ca, sub), sets, {"law": "neo-hookean", "Ca_s": ca, "Ca_E": ca / 3.0, "s": sub})
            rows.append(row)
            for base, ref_ca, (t, d) in refs:
                if abs(ref_ca - ca) < 1e-9 and t > 0.5:
                    dr = interpolate(ts, "D_r", t)
                    versus.append({"source": base, "Ca_s": ca, "s": sub, "t": t, "D_ref": d, "D_r_capsim": dr,
                                   "Dxy_capsim": interpolate(ts, "Dxy", t), "capsim/ref-1": dr / d - 1.0})
    write_csv(os.path.join(args.results, "large-ca%s.csv" % args.suffix), rows)
    table(rows, ["law", "Ca_s", "Ca_E", "s", "Dxy", "D_r", "D_section", "D_r_t8", "D_r_peak", "t_peak", "area_ratio_max", "wall_s", "status"])
    if versus:
        write_csv(os.path.join(args.results, "large-ca-vs-references%s.csv" % args.suffix), versus)
        table(versus, ["source", "Ca_s", "s", "t", "D_ref", "D_r_capsim", "Dxy_capsim", "capsim/ref-1"])


def cmd_small(args):
    """Dxy/Ca_s at small Ca_s, and the first-order coefficient from two Ca_s (Richardson in Ca_s)."""
    rows = []
    for law in args.laws:
        for sub in args.subdivisions:
            for ca in args.ca:
                sets = ["mesh.subdivisions=%d" % sub, "flow.capillary=%g" % ca, "time.t_end=%g" % args.t_end, "wall.law=%s" % law]
                row, ts = one(args, "small-%s-%g-s%d" % (law, ca, sub), sets, {"law": law, "Ca_s": ca, "s": sub})
                # The plateau before the compressed NH membrane wrinkles at the mesh scale (from
                # γ̇t ≈ 1.8 at s = 3, Ca_s = 0.02): mean over --window, not over the last time unit.
                w0, w1 = args.window
                row["Dxy_window"] = late_mean(ts, "Dxy", w0, w1)
                row["theta_window"] = late_mean(ts, "theta_deg", w0, w1)
                row["window"] = "%g-%g" % (w0, w1)
                row["Dxy/Ca_s"] = row["Dxy_window"] / ca
                rows.append(row)
    write_csv(os.path.join(args.results, "large-small%s.csv" % args.suffix), rows)
    table(rows, ["law", "s", "Ca_s", "window", "Dxy_window", "Dxy/Ca_s", "theta_window", "Dxy", "wall_s", "status"])


def cmd_power(args):
    """Energy balance: E(t) − E(0) against ∫ power dt (trapezoid on every step's row)."""
    rows = []
    for sub in args.subdivisions:
        for mass in ("consistent", "row-sum"):
            sets = ["mesh.subdivisions=%d" % sub, "time.t_end=%g" % args.t_end, "time.integrator=rk2", "time.dt=%g" % args.dt,
                    "time.on_failure=stop", "output.every=%g" % args.dt, "wall.mass_matrix=%s" % mass, "time.volume_correction=false"]
            s, out = run(args, "power-%s-s%d" % (mass, sub), sets)
            ts = timeseries(out)
            work, worst = 0.0, 0.0
            for a, b in zip(ts, ts[1:]):
                work += 0.5 * (a["power"] + b["power"]) * (b["t"] - a["t"])
                worst = max(worst, abs(work - (b["energy"] - ts[0]["energy"])))  # M q = ∂W/∂x: dE/dt = ∫ q·v dS
            dE = ts[-1]["energy"] - ts[0]["energy"]
            rows.append({"s": sub, "mass_matrix": mass, "dt": args.dt, "t_end": ts[-1]["t"], "E_end-E0": dE, "int_power_dt": work,
                         "relative_mismatch_end": abs(dE - work) / abs(dE), "max_mismatch/E_end": worst / abs(ts[-1]["energy"]),
                         "status": s["status"][:30], "cmd": s["_cmd"].replace(ROOT + "/", "")})
            print(rows[-1], file=sys.stderr)
    write_csv(os.path.join(args.results, "large-power%s.csv" % args.suffix), rows)
    table(rows, ["s", "mass_matrix", "dt", "t_end", "E_end-E0", "int_power_dt", "relative_mismatch_end", "max_mismatch/E_end", "status"])


def read_curve(path):
    """(t, D) pairs of a digitised curve ("t, D" or "t D") or of a Basilisk log (t r_min r_max D θ)."""
    pts = []
    with open(path) as f:
        for line in f:
            v = line.replace(",", " ").split()
            if len(v) >= 2:
                pts.append((float(v[0]), float(v[3] if len(v) >= 5 else v[1])))
    return sorted(pts)


def cmd_references(args):
    """Summaries of the published curves digitised in basilisk-C (path given by --data, not
    committed): D at the last time ≤ 8, its peak and when, for each code and Ca_E = Ca_s/3."""
    rows = []
    for name in sorted(os.listdir(args.data)):
        if not name.endswith((".csv", ".txt")):
            continue
        pts = read_curve(os.path.join(args.data, name))
        if not pts:
            continue
        base = name.rsplit(".", 1)[0]
        ca = float(base.split("ca")[-1].lstrip("_")) if "ca" in base else 0.2  # output.txt: the test's default CA
        upto8 = [p for p in pts if p[0] <= 8.0 + 1e-9]
        peak = max(upto8, key=lambda p: p[1])
        rows.append({"source": base, "Ca_E": ca, "Ca_s": 3 * ca, "t_last": upto8[-1][0], "D_last": upto8[-1][1],
                     "D_peak": peak[1], "t_peak": peak[0], "points": len(pts)})
    write_csv(os.path.join(args.results, "large-references.csv"), rows)
    table(rows, ["source", "Ca_E", "Ca_s", "t_last", "D_last", "D_peak", "t_peak", "points"])


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("study", choices=["levers", "ca", "small", "power", "references"])
    p.add_argument("--data", help="references: basilisk-wiki/sandbox/huet/tests/lagrangian_caps/data/nh_shear_3d of a checkout of comphy-lab/basilisk-C")
    p.add_argument("--bin", default=os.path.join(ROOT, "build", "bin"))
    p.add_argument("--out", default="/tmp/capsim-large")
    p.add_argument("--results", default=os.path.join(ROOT, "bench", "results"))
    p.add_argument("--suffix", default="", help="appended to the CSV name (large-levers-SUFFIX.csv)")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--set", action="append")
    p.add_argument("--levers", nargs="+", choices=list(LEVERS))
    p.add_argument("--laws", nargs="+", default=["neo-hookean"])
    p.add_argument("--ca", nargs="+", type=float, default=[0.6])
    p.add_argument("--subdivisions", nargs="+", type=int, default=[3])
    p.add_argument("--t-end", type=float, default=10.0)
    p.add_argument("--dt", type=float, default=0.002)
    p.add_argument("--window", nargs=2, type=float, default=[1.0, 1.5], help="small: the time window of the plateau")
    p.add_argument("--reuse", action="store_true", help="re-tabulate runs whose folder under --out already has a summary.json")
    args = p.parse_args()
    {"levers": cmd_levers, "ca": cmd_ca, "small": cmd_small, "power": cmd_power, "references": cmd_references}[args.study](args)


if __name__ == "__main__":
    main()
