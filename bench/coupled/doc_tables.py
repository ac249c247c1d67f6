#!/usr/bin/env python3
"""Runs behind two tables of the docs, written to CSVs (every run a real `capsim run`):

  bench/coupled/doc_tables.py default-scene      # README: steps, evaluations, steady Dxy of scenes/default.toml
                                                 # (and the tank-treading marker at γ̇t = 1, 4, 10: validation.md)
  bench/coupled/doc_tables.py shell-vs-membrane  # docs/validation.md: shell (α = 0.01) vs membrane, RK2, t ≤ 3

Options: --bin build/bin, --out bench/results, --work /tmp/capsim-doc-tables (run folders).
"""
import argparse, csv, json, os, subprocess, time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def capsim_run(args, name, sets):
    """One `capsim run` of scenes/default.toml with --set options; returns (run dir, command, seconds)."""
    out = os.path.join(args.work, name)
    cmd = [os.path.join(args.bin, "capsim"), "run", os.path.join(ROOT, "scenes", "default.toml"), "--out", out, "--quiet"]
    for s in sets:
        cmd += ["--set", s]
    t0 = time.time()
    subprocess.run(cmd, check=True)
    return out, " ".join(cmd), time.time() - t0


def read_rows(run_dir):
    with open(os.path.join(run_dir, "timeseries.csv")) as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def write_csv(path, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    print("wrote", path)


def default_scene(args):
    out, cmd, seconds = capsim_run(args, "default", [])
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    write_csv(os.path.join(args.out, "default-scene.csv"), [{
        "status": s["status"], "nodes": s["nodes"], "steps": s["steps"], "rejected_steps": s["rejected_steps"],
        "fluid_evaluations": s["fluid_evaluations"], "wall_evaluations": s["wall_evaluations"],
        "steady_Dxy": s["steady"]["Dxy"], "steady_theta_deg": s["steady"]["theta_deg"],
        "volume_error": s["steady"]["volume_error"], "wall_time_s": round(s["wall_time_s"], 2),
        **{"marker_angle_deg_t%g" % t: r["marker_angle_deg"] for r in read_rows(out) for t in (1, 4, 10)
           if abs(r["t"] - t) < 1e-9},
        "load_average_1min": os.getloadavg()[0], "command": cmd}])


def shell_vs_membrane(args):
    rows = []
    for law, sub in [("neo-hookean", 2), ("neo-hookean", 3), ("skalak", 2), ("hooke", 2)]:
        runs = {}
        for model in ("membrane", "shell"):
            sets = ["time.integrator=rk2", "mesh.subdivisions=%d" % sub, "solvers.threads=1", "wall.model=" + model,
                    "wall.law=" + law, "wall.thickness=0.01", "time.t_end=3", "output.every=0.25"]
            out, cmd, _ = capsim_run(args, "svm-%s-s%d-%s" % (law, sub, model), sets)
            runs[model] = (read_rows(out), cmd)
        for m, s in zip(runs["membrane"][0], runs["shell"][0]):
            rows.append({"law": law, "s": sub, "t": m["t"], "Dxy_membrane": m["Dxy"], "Dxy_shell": s["Dxy"],
                         "rel_diff": abs(s["Dxy"] - m["Dxy"]) / m["Dxy"] if m["Dxy"] else 0.0,
                         "theta_membrane": m["theta_deg"], "theta_shell": s["theta_deg"],
                         "newton_iterations": s["newton_iterations"], "command_shell": runs["shell"][1]})
    write_csv(os.path.join(args.out, "shell-vs-membrane.csv"), rows)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("table", choices=["default-scene", "shell-vs-membrane"])
    p.add_argument("--bin", default=os.path.join(ROOT, "build", "bin"))
    p.add_argument("--out", default=os.path.join(ROOT, "bench", "results"))
    p.add_argument("--work", default="/tmp/capsim-doc-tables")
    args = p.parse_args()
    {"default-scene": default_scene, "shell-vs-membrane": shell_vs_membrane}[args.table](args)


if __name__ == "__main__":
    main()
