#!/usr/bin/env python3
"""The runs behind docs/validation.md's "MITC3 shell benchmarks" tables, written to one CSV
(each row a real `capsim-shell benchmark NAME --n N --element E [--thickness T] --json`, one thread):

  bench/wall/linear_tables.py          # bench/results/mitc3-linear.csv

Rows: table "refinement" (the four problems, both elements, N = 4 … 64), "thickness" (N = 16,
clamped plate t/a = 1e-1 … 1e-4, pinched hemisphere t = 0.04 … 0.00004) and "locking" (plain
MITC3, clamped plate t/a = 1e-4, N = 16 … 128), "capsule-h/t" (clamped plate at N = 16, both elements,
the thickness giving h/t = 1.9 … 30 with h the mean edge of the quarter plate's grid, (2 + √2)/3 · (a/2)/N:
the h/t of the capsule walls) and "other" (single values quoted in the text: MITC3+ plate t/a = 1e-4 at
N = 8; pinched cylinder and Scordelis-Lo at a tenth of their thickness, N = 16). Seconds depend on the machine's load (the load
average is in the row). Options: --bin build/bin, --out bench/results.
"""
import argparse, json, math, os, subprocess

from sze_tables import write_csv

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PROBLEMS = ["scordelis-lo", "pinched-cylinder", "pinched-hemisphere", "clamped-plate"]


def cases():
    for name in PROBLEMS:
        for element in ["mitc3", "mitc3+"]:
            for n in [4, 8, 16, 32, 64]:
                yield "refinement", name, element, n, None
    for element in ["mitc3", "mitc3+"]:
        for t in [1e-1, 1e-2, 1e-3, 1e-4]:
            yield "thickness", "clamped-plate", element, 16, t
        for t in [0.04, 0.004, 0.0004, 0.00004]:
            yield "thickness", "pinched-hemisphere", element, 16, t
    for n in [16, 32, 64, 128]:
        yield "locking", "clamped-plate", "mitc3", n, 1e-4
    h = (2 + math.sqrt(2)) / 3 * 0.5 / 16
    for h_over_t in [1.9, 2.5, 3.8, 7.6, 15.2, 30]:
        for element in ["mitc3", "mitc3+"]:
            yield "capsule-h/t", "clamped-plate", element, 16, h / h_over_t
    yield "other", "clamped-plate", "mitc3+", 8, 1e-4
    yield "other", "pinched-cylinder", "mitc3+", 16, 0.3
    yield "other", "scordelis-lo", "mitc3+", 16, 0.025


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--bin", default=os.path.join(ROOT, "build", "bin"))
    p.add_argument("--out", default=os.path.join(ROOT, "bench", "results"))
    args = p.parse_args()
    env = dict(os.environ, OMP_NUM_THREADS="1")
    rows = []
    for table, name, element, n, t in cases():
        cmd = ["benchmark", name, "--n", str(n), "--element", element]
        if t is not None:
            cmd += ["--thickness", repr(t)]
        cmd += ["--json"]
        out = subprocess.run([os.path.join(args.bin, "capsim-shell")] + cmd, check=True, capture_output=True,
                             text=True, env=env).stdout
        r = json.loads(out)
        rows.append({"table": table, "benchmark": name, "element": r["element"], "n": n, "thickness": r["thickness"],
                     "value": r["value"], "reference": r["reference"], "normalized": r["normalized"],
                     "dofs": r["dofs"], "seconds": r["seconds"], "status": r["status"],
                     "load_average_1min": os.getloadavg()[0], "command": "capsim-shell " + " ".join(cmd)})
        print(f"{table} {name} {element} N = {n} t = {r['thickness']}: {r['normalized']:.4f}", flush=True)
    write_csv(os.path.join(args.out, "mitc3-linear.csv"), rows)


if __name__ == "__main__":
    main()
