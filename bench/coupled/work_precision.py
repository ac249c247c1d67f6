#!/usr/bin/env python3
"""Work–precision study (docs/performance.md, "Work against error"): for each scene,
run capsim's default configuration, the thesis' scheme and one-lever-at-a-time variants at
several meshes; record wall time, CPU time, evaluations and peak memory; measure the error
against a converged reference; write one CSV per scene and a PNG plot per scene.

  bench/coupled/work_precision.py run [--scenes nh-shear-0.6 ...] [--configs ...] [--threads 1]
  bench/coupled/work_precision.py report            # tables (markdown) + PNG plots

The thesis' scheme (seed §3.1, §3.4, §4.2 and Eq. 3.7, 3.23–3.25): flat facets, the 12-point
rule on every element, the consistent mass matrix, fixed-step RK2 at the seed's
γ̇Δt = 5e-3 for Ca_s ≥ 0.5 decreased in proportion below (seed §6.2.3: "We use γ̇Δt = 5e-3 for
Ca_s ≥ 0.5 and decrease the time step proportionally for lower Ca_s"), relaxation for λ ≠ 1,
Dxy from the flat facets' inertia.

Reference of a scene: Richardson extrapolation (order 2, the observed space order) of capsim's
default at the two finest meshes run (s = 3, 4), row by row of Dxy(t) and θ(t); the time and
quadrature errors of those runs are ≥ 10× below the mesh error (docs/performance.md). Errors:
steady Dxy relative, steady θ in degrees, and max over γ̇t ∈ [0, 8] of |Dxy(t) − Dxy_ref(t)|
relative to the reference's steady Dxy.

Time: the CSV has the wall time and the CPU time (user + system) of capsim and its two servers;
the plots use the CPU time, which is the wall time of a run on an idle machine (one thread per
server, the processes take turns) and is far less disturbed by other work on a shared machine.

Runs already present in the CSV are not repeated (delete a row to redo it); skipped ones are. --max-estimate S
skips a run whose estimated cost (evaluations × measured cost per evaluation) exceeds S seconds
and records it as skipped, with the estimate.
"""
import argparse, csv, json, math, os, resource, subprocess, sys, time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from study import ROOT, timeseries  # noqa: E402

T_END = 10.0
EVERY = 0.1
LINF_WINDOW = 8.0

SCENES = {
    "nh-shear-0.6": ["flow.capillary=0.6"],
    "nh-shear-0.3": ["flow.capillary=0.3"],
    "nh-shear-0.05": ["flow.capillary=0.05"],
    "nh-shear-0.6-l5": ["flow.capillary=0.6", "flow.viscosity_ratio=5"],
    "nh-shear-0.3-l5": ["flow.capillary=0.3", "flow.viscosity_ratio=5"],
    "nh-shear-0.05-l5": ["flow.capillary=0.05", "flow.viscosity_ratio=5"],
    "sk-hyperbolic-0.1": ["flow.capillary=0.1", "flow.kind=hyperbolic", "wall.law=skalak"],
}


def scene_ca(name):
    return float([s for s in SCENES[name] if s.startswith("flow.capillary=")][0].split("=")[1])


def scene_lambda(name):
    v = [s for s in SCENES[name] if s.startswith("flow.viscosity_ratio=")]
    return float(v[0].split("=")[1]) if v else 1.0


def thesis(s, ca):
    dt = 0.005 * min(1.0, ca / 0.5)
    return ["mesh.subdivisions=%d" % s, "solvers.fluid_quadrature=full", "solvers.fluid_geometry=flat",
            "wall.mass_matrix=consistent", "output.shape_measure=flat", "time.integrator=rk2", "time.dt=%g" % dt,
            "solvers.fluid_method=relaxation"]


# name → (kind, function of Ca giving overrides). "capsim" = the shipped defaults.
def configs(ca):
    c = {}
    for s in (2, 3, 4):
        c["thesis-s%d" % s] = ("thesis", s, thesis(s, ca))
        c["capsim-s%d" % s] = ("capsim", s, ["mesh.subdivisions=%d" % s])
    c["capsim-s5"] = ("reference", 5, ["mesh.subdivisions=5"])
    for s in (2, 3):
        c["thesis-adaptive-rk-s%d" % s] = ("lever", s, thesis(s, ca)[:-3] + ["time.integrator=adaptive-rkc2"] + thesis(s, ca)[-1:])
    levers = {
        "consistent-mass": ["wall.mass_matrix=consistent"],
        "flat-measure": ["output.shape_measure=flat"],
        "flat-geometry": ["solvers.fluid_geometry=flat"],
        "full-quadrature": ["solvers.fluid_quadrature=full"],
        "rk2-auto-dt": ["time.integrator=rk2"],
        "tol-1e-3": ["time.tolerance=1e-3"],
        "tol-1e-5": ["time.tolerance=1e-5"],
        "relaxation": ["solvers.fluid_method=relaxation"],
    }
    for k, v in levers.items():
        c["capsim-s3-" + k] = ("lever", 3, ["mesh.subdivisions=3"] + v)
    if ca <= 0.05:
        # Stiff scene: fixed-dt RK2 up to its stability limit, against adaptive RKC2 (the target:
        # adaptive stepping must need ≥ 3× fewer evaluations than the best fixed dt).
        for dt in (0.002, 0.004, 0.008, 0.016):
            c["capsim-s3-rk2-dt%g" % dt] = ("lever", 3, ["mesh.subdivisions=3", "time.integrator=rk2", "time.dt=%g" % dt])
        c["capsim-s3-tol-1e-6"] = ("lever", 3, ["mesh.subdivisions=3", "time.tolerance=1e-6"])
    return c


# Measured cost of one coupled evaluation (fluid + wall), one thread, s → seconds; × GMRES/
# relaxation iterations for λ ≠ 1 (docs/performance.md). Used only to skip runs that would not fit.
COST = {2: 0.004, 3: 0.012, 4: 0.12, 5: 1.4}


def estimate(kind, s, sets, ca, lam):
    dt = next((float(x.split("=")[1]) for x in sets if x.startswith("time.dt=")), None)
    integ = next((x.split("=")[1] for x in sets if x.startswith("time.integrator=")), "adaptive-rkc2")
    if integ == "rk2":
        if dt is None:
            dx = {2: 0.2993, 3: 0.1507, 4: 0.0755, 5: 0.0378}[s]
            dt = 0.12 * dx * ca
        evals = 2 * T_END / dt
    else:
        evals = {2: 300, 3: 550, 4: 1000, 5: 1500}[s] * (1 + 0.3 / max(ca, 0.05) ** 0.5)
    factor = 1.0 if lam == 1 else (12.0 if "solvers.fluid_method=relaxation" in sets else 7.0)
    full = "solvers.fluid_quadrature=full" in sets
    return evals * COST[s] * factor * (1.0 if full or s < 4 else 0.55)


def run_one(args, scene, name, sets):
    out = os.path.join(args.runs, scene, name)
    cmd = [os.path.join(args.bin, "capsim"), "run", os.path.join(ROOT, "scenes", "default.toml"), "--out", out, "--force", "--quiet",
           "--set", "time.t_end=%g" % T_END, "--set", "output.every=%g" % EVERY, "--set", "output.checkpoint_every=2",
           "--set", "solvers.threads=%d" % args.threads]
    for s in SCENES[scene] + sets:
        cmd += ["--set", s]
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.time()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.time() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    try:
        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
    except (OSError, ValueError):
        summary = {"status": "failed: no summary (%s)" % p.stderr.strip()[-200:]}
    return summary, out, wall, cpu, " ".join(cmd)


def status_text(summary):
    """status, with the cause of a failed run (summary.json keeps it in "message")."""
    status = summary.get("status", "?")
    return status + ": " + summary["message"] if status == "failed" and summary.get("message") else status


def csv_path(args, scene):
    return os.path.join(args.out, "wp-%s.csv" % scene)


FIELDS = ["scene", "config", "kind", "s", "status", "wall_s", "cpu_s", "fluid_evaluations", "wall_evaluations", "steps",
          "rejected_steps", "peak_mb_fluid", "peak_mb_shell", "peak_mb_capsim", "steady_Dxy", "steady_theta", "max_volume_error",
          "estimate_s", "command"]


def read_rows(path):
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return list(csv.DictReader(f))


def write_rows(path, rows, fields):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    tmp = path + ".tmp"
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, path)


def cmd_run(args):
    for scene in args.scenes:
        ca, lam = scene_ca(scene), scene_lambda(scene)
        path = csv_path(args, scene)
        # A skipped run is tried again (a larger --max-estimate may admit it now).
        rows = [r for r in read_rows(path) if not r["status"].startswith("skipped")]
        done = {r["config"] for r in rows}
        allc = configs(ca)
        for name in args.configs or list(allc):
            if name not in allc:
                sys.exit("unknown config %s (known: %s)" % (name, ", ".join(allc)))
            if name in done:
                continue
            kind, s, sets = allc[name]
            est = estimate(kind, s, sets, ca, lam)
            row = {"scene": scene, "config": name, "kind": kind, "s": s, "estimate_s": "%.0f" % est}
            if est > args.max_estimate:
                row["status"] = "skipped: estimated %.0f s > --max-estimate %g" % (est, args.max_estimate)
                print("%s %s: %s" % (scene, name, row["status"]), flush=True)
            else:
                summary, out, wall, cpu, cmd = run_one(args, scene, name, sets)
                ts = timeseries(out) if os.path.exists(os.path.join(out, "timeseries.csv")) else []
                st = summary.get("steady", {})
                pk = summary.get("peak_memory_mb", {})
                row.update({"status": status_text(summary)[:80], "wall_s": "%.2f" % wall, "cpu_s": "%.2f" % cpu,
                            "fluid_evaluations": summary.get("fluid_evaluations", ""),
                            "wall_evaluations": summary.get("wall_evaluations", ""), "steps": summary.get("steps", ""),
                            "rejected_steps": summary.get("rejected_steps", ""), "peak_mb_fluid": pk.get("fluid", ""),
                            "peak_mb_shell": pk.get("shell", ""), "peak_mb_capsim": pk.get("capsim", ""),
                            "steady_Dxy": st.get("Dxy", ""), "steady_theta": st.get("theta_deg", ""),
                            "max_volume_error": max((r["volume_error"] for r in ts), default=""), "command": cmd})
                print("%s %s: %s, %.1f s wall, %.1f s cpu, %s evaluations, Dxy %s" % (
                    scene, name, row["status"], wall, cpu, row["fluid_evaluations"], row["steady_Dxy"]), flush=True)
            rows.append(row)
            write_rows(path, rows, FIELDS)


def load_series(args, scene, name):
    out = os.path.join(args.runs, scene, name)
    p = os.path.join(out, "timeseries.csv")
    return timeseries(out) if os.path.exists(p) else None


def reference(args, scene):
    """Richardson (order 2, h ratio 2) of the two finest default runs, row by row: capsim-s4
    and capsim-s5 where s = 5 was run (then the s = 4 point's error is independent of it),
    else capsim-s3 and capsim-s4."""
    fine = "capsim-s5" if load_series(args, scene, "capsim-s5") else "capsim-s4"
    coarse = "capsim-s4" if fine == "capsim-s5" else "capsim-s3"
    a, b = load_series(args, scene, coarse), load_series(args, scene, fine)
    if not a or not b or len(a) != len(b):
        return None, None
    ref = []
    for x, y in zip(a, b):
        ref.append({"t": y["t"], "Dxy": y["Dxy"] + (y["Dxy"] - x["Dxy"]) / 3.0,
                    "theta_deg": y["theta_deg"] + (y["theta_deg"] - x["theta_deg"]) / 3.0})
    return ref, b


def steady(series, key):
    tail = [r[key] for r in series if r["t"] >= T_END - 1.0 - 1e-9]
    return sum(tail) / len(tail)


def errors(series, ref):
    d_ref = steady(ref, "Dxy")
    e_dxy = abs(steady(series, "Dxy") - d_ref) / d_ref
    e_theta = abs(steady(series, "theta_deg") - steady(ref, "theta_deg"))
    linf = max(abs(x["Dxy"] - y["Dxy"]) for x, y in zip(series, ref) if y["t"] <= LINF_WINDOW + 1e-9) / d_ref
    return e_dxy, e_theta, linf


def cmd_report(args):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        plt = None
        print("(no matplotlib: no plots; apt-get install python3-matplotlib)", file=sys.stderr)
    for scene in args.scenes:
        rows = read_rows(csv_path(args, scene))
        if not rows:
            continue
        ref, finest = reference(args, scene)
        if ref is None:
            print("## %s: no reference yet (needs capsim-s3 and capsim-s4, or s4 and s5)\n" % scene)
            continue
        d_ref = steady(ref, "Dxy")
        unc = abs(d_ref - steady(finest, "Dxy")) / d_ref
        out_rows = []
        for r in rows:
            ser = load_series(args, scene, r["config"]) if r["status"] == "completed" else None
            if ser and len(ser) == len(ref):
                e = errors(ser, ref)
                r.update({"err_Dxy": "%.3g" % e[0], "err_theta_deg": "%.3g" % e[1], "err_Linf": "%.3g" % e[2]})
            out_rows.append(r)
        write_rows(csv_path(args, scene), out_rows, FIELDS + ["err_Dxy", "err_theta_deg", "err_Linf"])
        print("## %s (reference steady Dxy %.6f, θ %.3f°, from %s; uncertainty ≈ %.1e = |ref − finest run|)\n" % (
            scene, d_ref, steady(ref, "theta_deg"), "capsim-s4, s5" if load_series(args, scene, "capsim-s5") else "capsim-s3, s4", unc))
        cols = ["config", "status", "wall_s", "cpu_s", "fluid_evaluations", "peak_mb_fluid", "err_Dxy", "err_theta_deg", "err_Linf"]
        print("| " + " | ".join(cols) + " |")
        print("|" + "---|" * len(cols))
        for r in out_rows:
            print("| " + " | ".join(str(r.get(c, ""))[:44] for c in cols) + " |")
        print()
        if plt is None:
            continue
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
        for ax, key, label in ((axes[0], "err_Dxy", "relative error of the steady Dxy"),
                               (axes[1], "err_Linf", "max |ΔDxy(t)| / Dxy∞ over γ̇t ∈ [0, 8]")):
            for kind, style, lab in (("thesis", "s-", "thesis' scheme (s = 2, 3, 4)"), ("capsim", "o-", "capsim default (s = 2, 3, 4)")):
                pts = sorted((int(r["s"]), float(r[key]), float(r["cpu_s"])) for r in out_rows
                             if r["kind"] == kind and r.get(key) and float(r[key]) > 0)
                if pts:
                    ax.loglog([p[1] for p in pts], [p[2] for p in pts], style, label=lab)
                    for s, e, w in pts:
                        ax.annotate("s=%d" % s, (e, w), textcoords="offset points", xytext=(4, 4), fontsize=7)
            lev = [(r["config"].replace("capsim-s3-", "").replace("thesis-", "T-"), float(r[key]), float(r["cpu_s"]))
                   for r in out_rows if r["kind"] == "lever" and r.get(key) and float(r[key]) > 0]
            if lev:
                ax.loglog([p[1] for p in lev], [p[2] for p in lev], "x", color="gray", label="one lever changed (s = 3)")
                for n, e, w in lev:
                    ax.annotate(n, (e, w), textcoords="offset points", xytext=(3, -8), fontsize=6, color="gray")
            ax.axvline(unc, color="k", lw=0.5, ls=":")
            ax.set_xlabel(label)
            ax.set_ylabel("CPU time of the 3 processes [s] (1 thread each)")
            ax.grid(True, which="both", lw=0.3)
        axes[0].legend(fontsize=7)
        fig.suptitle("%s: work against error, γ̇t = 0 → %g" % (scene, T_END))
        fig.tight_layout()
        png = os.path.join(ROOT, "docs", "figures", "wp-%s.png" % scene)
        os.makedirs(os.path.dirname(png), exist_ok=True)
        fig.savefig(png, dpi=110)
        plt.close(fig)
        print("![%s](figures/wp-%s.png)\n" % (scene, scene))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("command", choices=["run", "report"])
    p.add_argument("--scenes", nargs="+", default=list(SCENES), choices=list(SCENES))
    p.add_argument("--configs", nargs="+")
    p.add_argument("--bin", default=os.path.join(ROOT, "build", "bin"))
    p.add_argument("--out", default=os.path.join(ROOT, "bench", "results"))
    p.add_argument("--runs", default="/tmp/capsim-wp", help="run folders (large; not committed)")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--max-estimate", type=float, default=900.0)
    args = p.parse_args()
    {"run": cmd_run, "report": cmd_report}[args.command](args)


if __name__ == "__main__":
    main()
