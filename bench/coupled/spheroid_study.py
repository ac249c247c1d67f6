#!/usr/bin/env python3
"""The chapter 6-7 studies of docs/validation.md ("Chapters 6-7: spheroidal capsules"): collect a
finished `capsim sweep` of scenes/study_*.toml into bench/results/ and docs/figures/.

  bench/coupled/spheroid_study.py collect SWEEP_DIR --name c2sk
      bench/results/study-c2sk.csv          summary.csv's id, varied keys, status, t, steps,
                                            wall_time_s; the motion fields of this build's
                                            `capsim analyze motion`; the last volume_error
      bench/results/study-c2sk-series.csv   id, t, zeta_deg, xi_deg, energy, Dxy, volume_error,
                                            tip_z of every point, thinned to rows every --every
      docs/figures/study-c2sk-angles.png    zeta(t) and xi(t) of every point (+ .csv: the cells drawn)
  bench/coupled/spheroid_study.py phases RUN_DIR --at 150 350 --name hysteresis
      bench/results/study-hysteresis-phases.csv: `capsim analyze motion RUN_DIR --from T1 --to T2
      --json` of each phase [0, T1], [T1, T2], ..., [Tn, t_end] (a flow.capillary_after schedule);
      with --series also bench/results/study-hysteresis-series.csv and its angles figure, as collect
  bench/coupled/spheroid_study.py compare deciding-s4 c2sk oblate oblate-viscous --name deciding-s4
      bench/results/study-deciding-s4-compare.csv: one row per run of every physical point (shape,
      Ca_s, zeta0, lambda; the volume-drift and hysteresis runs left out) that more than one of the
      collected studies ran, labelled by its mesh and time tolerance, with the motion fields of
      each study's CSV; docs/figures/study-deciding-s4-compare.png: zeta(t) and xi(t) of those runs
      from the studies' series CSVs, one panel per point. A point's keys come from its CSV row,
      else its spec's [set] (scenes/study_NAME.toml, '-' read as '_'), else the base scene.
Run with Debian's /usr/bin/python3 (python3-matplotlib), from the repository root.
"""
import argparse
import csv
import json
import math
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SERIES = ["t", "zeta_deg", "xi_deg", "energy", "Dxy", "volume_error", "tip_z"]
MOTION = ["regime", "regime_reason", "period", "zeta_max_deg", "zeta_mean_deg", "xi_mean_deg", "energy_mean",
          "tau_zeta", "tau_xi"]


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def write_csv(path, header, rows):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        w.writerows(rows)
    print(path)


def thinned_series(run_dir, every):
    """Rows of SERIES at t = 0, every, 2 every, ... (the rows the run wrote at those times)."""
    header, rows = read_csv(os.path.join(run_dir, "timeseries.csv"))
    col = [header.index(c) for c in SERIES]
    out, next_t = [], 0.0
    for r in rows:
        t = float(r[0])
        if t >= next_t - 1e-9:
            out.append([r[i] for i in col])
            next_t = math.floor(t / every + 1e-9) * every + every
    return out


def analyze(run, a=None, b=None):
    """`capsim analyze motion RUN --json [--from a --to b]` with this build's analysis."""
    cmd = [os.path.join(ROOT, "build", "bin", "capsim"), "analyze", "motion", run, "--json"]
    if a is not None:
        cmd += ["--from", repr(a), "--to", repr(b)]
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)


def last_cell(run, column):
    header, rows = read_csv(os.path.join(run, "timeseries.csv"))
    return rows[-1][header.index(column)] if rows else ""


def collect(args):
    """summary.csv without the steady_* columns; the motion fields re-read from this build's
    `capsim analyze motion` (a run's summary.json holds the analysis of the build that ran it)."""
    header, rows = read_csv(os.path.join(args.sweep, "summary.csv"))
    keep = [h for h in header if not h.startswith("steady_") and h not in MOTION]
    extra = ["zeta_min_deg", "xi_min_deg", "xi_max_deg", "axis_z_min", "axis_z_max", "axis_turn_deg", "period_source"]
    out = []
    for r in rows:
        run = os.path.join(args.sweep, "runs", r[0])
        m = analyze(run) if os.path.isfile(os.path.join(run, "timeseries.csv")) else {}
        out.append([r[header.index(h)] for h in keep] + [m.get(k) for k in MOTION + extra] +
                   [last_cell(run, "volume_error") if m else ""])
    write_csv(os.path.join(ROOT, "bench", "results", f"study-{args.name}.csv"), keep + MOTION + extra + ["volume_error_end"], out)
    series = []
    for r in rows:
        run = os.path.join(args.sweep, "runs", r[0])
        if os.path.isfile(os.path.join(run, "timeseries.csv")):
            series += [[r[0]] + s for s in thinned_series(run, args.every)]
    write_csv(os.path.join(ROOT, "bench", "results", f"study-{args.name}-series.csv"), ["id"] + SERIES, series)
    plot_angles(series, os.path.join(ROOT, "docs", "figures", f"study-{args.name}-angles"), args.title or args.name)


LABELS = {"capillary": "Ca_s", "orientation_deg": "ζ0", "aspect_ratio": "a/b", "viscosity_ratio": "λ", "volume_correction": "volume correction",
          "element": "", "subdivisions": "s"}


def point_label(pid):
    """'capillary=0.2_orientation_deg=45.0_t_end=200.0' -> ['Ca_s=0.2', 'ζ0=45.0'] (t_end left out)."""
    parts = [(k.strip("_"), v) for k, v in re.findall(r"([a-z_]+)=([^_]+)", pid)]
    return [f"{LABELS[k]}={v}" if LABELS[k] else v for k, v in parts if k in LABELS]


def plot_angles(series, stem, title):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(7.5, 5.5), dpi=100, layout="constrained")
    ax_z, ax_x = fig.subplots(2, 1, sharex=True)
    ids = list(dict.fromkeys(s[0] for s in series))
    for pid in ids:
        pts = [s for s in series if s[0] == pid]
        t = [float(p[1]) for p in pts]
        label = ", ".join(point_label(pid))
        ax_z.plot(t, [float(p[2]) for p in pts], lw=0.8, label=label)
        ax_x.plot(t, [float(p[3]) for p in pts], lw=0.8)
    ax_z.set_ylabel("ζ (degrees)")
    ax_x.set_ylabel("ξ (degrees)")
    ax_x.set_xlabel("γ̇t (time, units of 1/γ̇)")
    for ax in (ax_z, ax_x):
        ax.set_ylim(-3, 93)
        ax.grid(alpha=0.3)
    if any(point_label(pid) for pid in ids):
        ax_z.legend(fontsize=7, ncol=2)
    fig.suptitle(title, fontsize=10)
    fig.savefig(stem + ".png")
    plt.close(fig)
    write_csv(stem + ".csv", ["id", "t", "zeta_deg", "xi_deg"], [s[:4] for s in series])
    print(stem + ".png")


def phases(args):
    with open(os.path.join(args.run, "summary.json")) as f:
        t_end = float(json.load(f)["t"])
    edges = [0.0] + list(args.at) + [t_end]
    rows = []
    for a, b in zip(edges[:-1], edges[1:]):
        m = analyze(args.run, a, b)
        rows.append([a, b] + [m.get(k) for k in MOTION] + [m["zeta_min_deg"], m["xi_min_deg"], m["xi_max_deg"],
                                                             m["axis_z_min"], m["axis_z_max"]])
    write_csv(os.path.join(ROOT, "bench", "results", f"study-{args.name}-phases.csv"),
              ["from", "to"] + MOTION + ["zeta_min_deg", "xi_min_deg", "xi_max_deg", "axis_z_min", "axis_z_max"], rows)
    if args.series:
        series = [[os.path.basename(os.path.normpath(args.run))] + r for r in thinned_series(args.run, args.every)]
        write_csv(os.path.join(ROOT, "bench", "results", f"study-{args.name}-series.csv"), ["id"] + SERIES, series)
        plot_angles(series, os.path.join(ROOT, "docs", "figures", f"study-{args.name}-angles"), args.title or args.name)


POINT = ["capsule.aspect_ratio", "flow.capillary", "capsule.orientation_deg", "flow.viscosity_ratio"]
RUN = ["mesh.element", "mesh.subdivisions", "time.tolerance"]
COMPARED = ["status", "t", "steps", "wall_time_s", "regime", "period", "zeta_min_deg", "zeta_max_deg",
            "zeta_mean_deg", "xi_min_deg", "xi_max_deg", "xi_mean_deg", "energy_mean", "tau_zeta", "tau_xi",
            "axis_z_min", "axis_z_max"]


def study_keys(name):
    """key -> value of the study's spec [set] over its base scene (dotted keys)."""
    import tomllib

    spec_path = os.path.join(ROOT, "scenes", "study_" + name.replace("-", "_") + ".toml")
    with open(spec_path, "rb") as f:
        spec = tomllib.load(f)
    with open(os.path.join(os.path.dirname(spec_path), spec["scene"]), "rb") as f:
        base = tomllib.load(f)
    keys = {f"{sec}.{k}": v for sec, table in base.items() if isinstance(table, dict) for k, v in table.items()}
    keys.update(spec.get("set", {}))
    return keys


def study_runs(name):
    """(point, run label, row) of every point of bench/results/study-NAME.csv that is one physical
    point: the volume-drift (volume_correction = false) and scheduled (capillary_after) runs are not."""
    defaults = study_keys(name)
    header, rows = read_csv(os.path.join(ROOT, "bench", "results", f"study-{name}.csv"))
    out = []
    for r in rows:
        cell = dict(zip(header, r))

        def value(k):
            return cell[k] if cell.get(k, "") != "" else defaults.get(k, "")

        if str(value("time.volume_correction")).lower() == "false" or value("flow.capillary_after") not in ("", []):
            continue
        point = tuple(float(value(k) or 1.0) for k in POINT)
        tol = float(value("time.tolerance"))
        label = f"{value('mesh.element').upper()} s = {value('mesh.subdivisions')}, tolerance " + \
            ("7 dx^3" if tol == 0 else f"{tol:g}")
        out.append((point, label, name, cell))
    return out


def compare(args):
    runs = [r for name in args.studies for r in study_runs(name)]
    points = {}
    for point, label, name, cell in runs:
        points.setdefault(point, []).append((label, name, cell))
    shared = {p: v for p, v in sorted(points.items()) if len({label for label, _, _ in v}) > 1}
    rows = [[*p, label, name, cell["id"]] + [cell.get(k, "") for k in COMPARED]
            for p, v in shared.items() for label, name, cell in v]
    write_csv(os.path.join(ROOT, "bench", "results", f"study-{args.name}-compare.csv"),
              ["aspect_ratio", "capillary", "orientation_deg", "viscosity_ratio", "run", "study", "id"] + COMPARED, rows)
    series = {}
    for name in args.studies:
        header, srows = read_csv(os.path.join(ROOT, "bench", "results", f"study-{name}-series.csv"))
        for r in srows:
            series.setdefault((name, r[0]), []).append(r[1:4])
    plot_compare(shared, series, os.path.join(ROOT, "docs", "figures", f"study-{args.name}-compare"))


def plot_compare(shared, series, stem):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(shared)
    if n == 0:
        print("no point was run by more than one of these studies: no figure")
        return
    cols = 2
    fig = plt.figure(figsize=(11, 2.6 * math.ceil(n / cols)), dpi=90, layout="constrained")
    axes = fig.subplots(math.ceil(n / cols), cols, squeeze=False).ravel()
    cells = []
    for ax, (p, v) in zip(axes, shared.items()):
        for k, (label, name, cell) in enumerate(v):
            pts = series.get((name, cell["id"]), [])
            t = [float(s[0]) for s in pts]
            colour = f"C{k}"
            ax.plot(t, [float(s[1]) for s in pts], lw=0.8, color=colour, label=f"ζ, {label}")
            ax.plot(t, [float(s[2]) for s in pts], lw=0.6, ls="--", color=colour, label=f"ξ, {label}")
            cells += [[*p, label, *s] for s in pts]
        shape = "C2SK a/b = 2" if p[0] > 1 else f"oblate a/b = {p[0]:g}"
        ax.set_title(f"{shape}, Ca_s = {p[1]:g}, ζ0 = {p[2]:g}°" + (f", λ = {p[3]:g}" if p[3] != 1 else ""),
                     fontsize=9)
        ax.set_ylim(-3, 93)
        ax.grid(alpha=0.3)
        ax.set_ylabel("angle (degrees)", fontsize=8)
        ax.legend(fontsize=6, ncol=2)
    for ax in axes[n:]:
        ax.set_visible(False)
    for ax in axes[max(0, n - cols):n]:
        ax.set_xlabel("γ̇t (time, units of 1/γ̇)")
    fig.savefig(stem + ".png")
    plt.close(fig)
    write_csv(stem + ".csv", ["aspect_ratio", "capillary", "orientation_deg", "viscosity_ratio", "run", "t",
                              "zeta_deg", "xi_deg"], cells)
    print(stem + ".png")


def main(argv):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    c = sub.add_parser("collect")
    c.add_argument("sweep")
    c.add_argument("--name", required=True)
    c.add_argument("--title")
    c.add_argument("--every", type=float, default=1.0, help="series row interval (gamma_dot t)")
    h = sub.add_parser("phases")
    h.add_argument("run")
    h.add_argument("--at", type=float, nargs="+", required=True)
    h.add_argument("--name", required=True)
    h.add_argument("--series", action="store_true", help="also the run's series CSV and angles figure, as collect")
    h.add_argument("--title")
    h.add_argument("--every", type=float, default=1.0, help="series row interval (gamma_dot t)")
    m = sub.add_parser("compare")
    m.add_argument("studies", nargs="+", help="names of collected studies (bench/results/study-NAME.csv)")
    m.add_argument("--name", required=True)
    args = p.parse_args(argv)
    {"collect": collect, "phases": phases, "compare": compare}[args.cmd](args)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
