#!/usr/bin/env python3
"""Coupled-run studies (docs/validation.md, "Coupled runs"): Ca_s sweeps, stability limits, and
space/time convergence of the steady Dxy. Every run is a real `capsim run` through both servers;
results go to a CSV and a markdown table on stdout.

  bench/coupled/study.py sweep --laws neo-hookean skalak hooke --ca 0.05 0.3 0.6 --flow shear
  bench/coupled/study.py stability --ca 0.05 0.2 0.6 --subdivisions 2 3 --integrators euler rk2
  bench/coupled/study.py convergence --ca 0.6 --subdivisions 2 3 4 --dts 0.04 0.02 0.01
Options common to all: --bin build/bin --out bench/results/NAME --threads N --set key=value.
"""
import argparse, csv, math, os, subprocess, sys, time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "post"))
from run_folder import read_scene, read_summary  # noqa: E402  (the one reader of a run folder)


def run(args, name, sets, quiet=True):
    """One capsim run; returns (summary dict, run dir)."""
    out = os.path.join(args.out, name)
    cmd = [os.path.join(args.bin, "capsim"), "run", os.path.join(ROOT, "scenes", "default.toml"), "--out", out, "--force", "--quiet"]
    for s in list(args.set or []) + ["solvers.threads=%d" % args.threads] + sets:
        cmd += ["--set", s]
    t0 = time.time()
    p = subprocess.run(cmd, capture_output=True, text=True)
    summary = read_summary(out)
    if summary is None:
        summary = {"status": "failed: no summary (%s)" % p.stderr.strip()[-200:], "steady": {}}
    summary["_seconds"] = time.time() - t0
    summary["_cmd"] = " ".join(cmd)
    return summary, out


def run_folder(out):
    """(scene.toml, summary.json) of a run folder as dicts, by post/run_folder.py; exits naming
    the folder when either is missing or unreadable (not a run folder, or a run still going)."""
    scene, summary = read_scene(out), read_summary(out)
    if not scene or summary is None:
        raise SystemExit("%s: no readable scene.toml and summary.json" % out)
    return scene, summary


def timeseries(out):
    with open(os.path.join(out, "timeseries.csv")) as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


def write_csv(path, rows):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)


def table(rows, cols):
    print("| " + " | ".join(cols) + " |")
    print("|" + "---|" * len(cols))
    for r in rows:
        print("| " + " | ".join(fmt(r.get(c, "")) for c in cols) + " |")


def fmt(v):
    if isinstance(v, float):
        return "%.4g" % v
    return str(v)


def cmd_sweep(args):
    rows = []
    for law in args.laws:
        for lam in args.lambdas:
            for ca in args.ca:
                name = "sweep-%s-%s-l%g-ca%g" % (args.flow, law, lam, ca)
                # The membrane's relaxation time grows like Ca_s: small Ca_s is steady early.
                t_end = min(args.t_end, max(3.0, 20.0 * ca)) if not args.fixed_t_end else args.t_end
                sets = ["wall.law=%s" % law, "flow.kind=%s" % args.flow, "flow.capillary=%g" % ca,
                        "flow.viscosity_ratio=%g" % lam, "time.t_end=%g" % t_end]
                s, out = run(args, name, sets)
                st = s.get("steady", {})
                ts = timeseries(out) if os.path.exists(os.path.join(out, "timeseries.csv")) else []
                tmin_late = min((r["tension_min"] for r in ts if r["t"] >= t_end - max(1, 0.1 * t_end)), default=float("nan"))
                # Drift of Dxy over the last 20 % of the run: ~0 at a steady state.
                late = [r for r in ts if r["t"] >= 0.8 * t_end]
                drift = (late[-1]["Dxy"] - late[0]["Dxy"]) / max(late[-1]["t"] - late[0]["t"], 1e-12) if len(late) > 1 else float("nan")
                rows.append({"flow": args.flow, "law": law, "lambda": lam, "Ca_s": ca, "status": (s["status"] + ": " + s.get("message", "") if s["status"] == "failed" else s["status"])[:40],
                             "Dxy": st.get("Dxy", float("nan")), "Dxy/Ca": st.get("Dxy", float("nan")) / ca,
                             "theta_deg": st.get("theta_deg", float("nan")), "tension_min/G_s": tmin_late * ca, "dDxy/dt_late": drift, "t_end": t_end,
                             "volume_error": st.get("volume_error", float("nan")), "steps": s.get("steps", 0),
                             "wall_s": round(s["_seconds"], 1)})
                print(rows[-1], file=sys.stderr)
    write_csv(os.path.join(args.out, "sweep-%s.csv" % args.flow), rows)
    table(rows, ["flow", "law", "lambda", "Ca_s", "Dxy", "Dxy/Ca", "theta_deg", "tension_min/G_s", "dDxy/dt_late", "t_end", "volume_error", "steps", "wall_s", "status"])


def stable(args, ca, sub, integ, dt):
    name = "stab-%s-%s-s%d-ca%g-dt%g" % (args.laws[0], integ, sub, ca, dt)
    sets = ["wall.law=%s" % args.laws[0], "flow.capillary=%g" % ca, "mesh.subdivisions=%d" % sub, "time.integrator=%s" % integ, "time.dt=%g" % dt,
            "time.t_end=%g" % args.t_end, "time.on_failure=stop", "output.every=%g" % max(dt, 0.05),
            "output.checkpoint_every=0", "time.max_volume_error=0.02"]
    s, out = run(args, name, sets)
    ok = s["status"] == "completed"
    if ok:
        # Instability can also show as a growing saw-tooth before the volume check trips.
        ts = timeseries(out)
        e = [r["energy"] for r in ts]
        ok = all(math.isfinite(x) for x in e) and max(e) < 50 * max(1e-12, e[len(e) // 2])
    return ok


def cmd_stability(args):
    rows = []
    for integ in args.integrators:
        for sub in args.subdivisions:
            for ca in args.ca:
                lo, hi = 0.0, None
                dt = 0.5 * ca * 0.4 / (2 ** (sub - 2))  # start near the expected limit
                # Bracket then bisect (geometric) to 10 %.
                for _ in range(12):
                    if stable(args, ca, sub, integ, dt):
                        lo = dt
                        if hi is None:
                            dt *= 2
                            continue
                    else:
                        hi = dt
                    if hi is not None and lo > 0 and hi / lo < 1.1:
                        break
                    dt = math.sqrt(lo * hi) if lo > 0 else hi / 2
                h = {0: 1.0515, 1: 0.5823, 2: 0.2993, 3: 0.1507, 4: 0.0755, 5: 0.0378}[sub]  # mean edge length (summary.json "dx")
                rows.append({"law": args.laws[0], "integrator": integ, "s": sub, "dx": h, "Ca_s": ca, "dt_max": lo,
                             "dt_max/(dx*Ca)": lo / (h * ca) if lo else float("nan")})
                print(rows[-1], file=sys.stderr)
    write_csv(os.path.join(args.out, "stability-%s.csv" % args.laws[0]), rows)
    table(rows, ["law", "integrator", "s", "dx", "Ca_s", "dt_max", "dt_max/(dx*Ca)"])


def cmd_convergence(args):
    rows = []
    for sub in args.subdivisions:
        for dt in args.dts:
            for integ in args.integrators:
                name = "conv-%s-s%d-dt%g" % (integ, sub, dt)
                sets = ["flow.capillary=%g" % args.ca[0], "mesh.subdivisions=%d" % sub, "time.integrator=%s" % integ,
                        "time.dt=%g" % dt, "time.t_end=%g" % args.t_end, "output.every=%g" % max(dt, 0.1),
                        "time.on_failure=stop"]  # a halved dt would change the dt being studied
                s, out = run(args, name, sets)
                ts = timeseries(out)
                rows.append({"integrator": integ, "s": sub, "dt": dt, "status": (s["status"] + ": " + s.get("message", "") if s["status"] == "failed" else s["status"])[:30],
                             "Dxy_end": ts[-1]["Dxy"] if ts else float("nan"),
                             "Dxy_steady": s.get("steady", {}).get("Dxy", float("nan")),
                             "Dxy_t2": next((r["Dxy"] for r in ts if abs(r["t"] - 2.0) < 1e-9), float("nan")),
                             "wall_s": round(s["_seconds"], 1)})
                print(rows[-1], file=sys.stderr)
    write_csv(os.path.join(args.out, "convergence.csv"), rows)
    table(rows, ["integrator", "s", "dt", "Dxy_t2", "Dxy_end", "Dxy_steady", "wall_s", "status"])


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("study", choices=["sweep", "stability", "convergence"])
    p.add_argument("--bin", default=os.path.join(ROOT, "build", "bin"))
    p.add_argument("--out", default=os.path.join(ROOT, "bench", "results"))
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--set", action="append")
    p.add_argument("--laws", nargs="+", default=["neo-hookean"])
    p.add_argument("--ca", nargs="+", type=float, default=[0.6])
    p.add_argument("--lambdas", nargs="+", type=float, default=[1.0])
    p.add_argument("--flow", default="shear")
    p.add_argument("--t-end", type=float, default=10.0)
    p.add_argument("--fixed-t-end", action="store_true", help="sweep: use --t-end for every Ca_s (default: min(t_end, max(3, 20 Ca_s)))")
    p.add_argument("--subdivisions", nargs="+", type=int, default=[3])
    p.add_argument("--integrators", nargs="+", default=["rk2"])
    p.add_argument("--dts", nargs="+", type=float, default=[0.02])
    args = p.parse_args()
    {"sweep": cmd_sweep, "stability": cmd_stability, "convergence": cmd_convergence}[args.study](args)


if __name__ == "__main__":
    main()
