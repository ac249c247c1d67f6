#!/usr/bin/env python3
"""The runs behind docs/validation.md's tables of the Sze, Liu & Lo (2004) nonlinear benchmarks,
written to CSVs (each a real `capsim-shell benchmark NAME --n N --steps S --json`, one thread):

  bench/wall/sze_tables.py hemisphere-nonlinear 8 16 32 64   # bench/results/sze-hemisphere-nonlinear.csv
  bench/wall/sze_tables.py slit-annular-plate 2 4 8 16 32    # bench/results/sze-slit-annular-plate.csv
  bench/wall/sze_tables.py rollup 8 16 32 64 --steps 20      # bench/results/sze-rollup.csv

One row per path point with a published or an exact value (λ = 0.1 … 1; the rollup: every step)
and mesh: the path values, the published (or exact) values there, and the run's DOFs, Newton
iterations, increments and seconds (which depend on the
machine's load: the load average is in the row). Options: --bin build/bin, --out bench/results,
--keep (keep the rows of the other meshes already in the CSV, so meshes can be run apart).
"""
import argparse, csv, json, os, subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def write_csv(path, rows):
    """rows (dicts with the same keys) to path, a header line first; prints the path."""
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    print(path)


def run(args, n):
    cmd = [os.path.join(args.bin, "capsim-shell"), "benchmark", args.name, "--n", str(n), "--steps", str(args.steps),
           "--json"]
    env = dict(os.environ, OMP_NUM_THREADS="1")
    out = subprocess.run(cmd, check=True, capture_output=True, text=True, env=env).stdout
    return json.loads(out), " ".join(cmd[1:])


def main():
    p = argparse.ArgumentParser()
    p.add_argument("name")
    p.add_argument("n", type=int, nargs="+")
    p.add_argument("--bin", default=os.path.join(ROOT, "build", "bin"))
    p.add_argument("--out", default=os.path.join(ROOT, "bench", "results"))
    p.add_argument("--keep", action="store_true")
    p.add_argument("--steps", type=int, default=10)
    args = p.parse_args()
    path = os.path.join(args.out, f"sze-{args.name}.csv")
    rows = []
    if args.keep and os.path.exists(path):
        with open(path) as f:
            rows = [r for r in csv.DictReader(f) if int(r["n"]) not in args.n]
    for n in args.n:
        r, cmd = run(args, n)
        load = os.getloadavg()[0]
        names = r["path_names"]
        for pt in r["path"]:
            if not pt["reference"] and not pt["exact"]:
                continue
            row = {"benchmark": r["name"], "n": n, "dofs": r["dofs"], "load_fraction": round(pt["load_fraction"], 12)}
            for k, name in enumerate(names):
                row[name] = pt["values"][k]
                if pt["reference"]:
                    row[name + "_published"] = pt["reference"][k]
                if pt["exact"]:
                    row[name + "_exact"] = pt["exact"][k]
            row.update({"newton_iterations": r["newton_iterations"], "increments": len(r["path"]),
                        "seconds": r["seconds"], "status": r["status"], "load_average_1min": load,
                        "command": "capsim-shell " + cmd})
            rows.append(row)
        print(f"{args.name} N = {n}: {r['seconds']:.1f} s, {r['status']}", flush=True)
    rows.sort(key=lambda r: (int(r["n"]), float(r["load_fraction"])))
    write_csv(path, rows)


if __name__ == "__main__":
    main()
