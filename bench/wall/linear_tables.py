#!/usr/bin/env python3
"""The runs behind docs/validation.md's "MITC3 shell benchmarks" tables, written to one CSV
(each row a real `capsim-shell benchmark NAME --n N --element E [--thickness T] --json`, one thread):

  bench/wall/linear_tables.py          # bench/results/mitc3-linear.csv

Rows: table "refinement" (the four problems, both elements, N = 4 … 64), "thickness" (N = 16,
clamped plate t/a = 1e-1 … 1e-4, pinched hemisphere t = 0.04 … 0.00004) and "locking" (plain
MITC3, clamped plate t/a = 1e-4, N = 16 … 128). Seconds depend on the machine's load (the load
average is in the row). Options: --bin build/bin, --out bench/results.
"""
import argparse, json, os, subprocess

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
