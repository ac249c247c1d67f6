#!/usr/bin/env python3
"""The runs behind docs/validation.md's "Small-deformation limit per law and per λ" tables that
the CI test (tests/integration/test_small_deformation.cpp) does not make itself: each law at
Ca_s = 0.025 on s = 2 and 3, and the three λ at Ca_s = 0.025 to γ̇t = 0.5. Every run is a real
`capsim run scenes/default.toml` (study.py's runner, one thread); the rows of its timeseries.csv
(t, Dxy, θ, D12, D13, D23, 7 digits) go to bench/results/small-deformation.csv with the case
(its scene keys: cases() below). The theory they are compared with is linear_theory() of the test, which prints it.

  bench/coupled/small_deformation.py            # bench/results/small-deformation.csv
Options: --bin build/bin --out DIR (run folders) --results bench/results.
"""
import argparse, os, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from study import ROOT, run, timeseries, write_csv  # noqa: E402

LAWS = {"neo-hookean": ["wall.law=neo-hookean"], "skalak": ["wall.law=skalak", "wall.skalak_c=10"],
        "hooke": ["wall.law=hooke", "wall.poisson=0"]}
CA = ["flow.capillary=0.025", "output.every=0.005"]
KEYS = ["Dxy", "theta_deg", "D12", "D13", "D23"]


def cases():
    for law, sets in LAWS.items():
        for s in (2, 3):
            t_end = 0.5 if (law, s) == ("hooke", 3) else 0.8  # T* = 20 or 32
            yield "%s-s%d" % (law, s), sets + CA + ["mesh.subdivisions=%d" % s, "time.t_end=%g" % t_end]
    for lam in ("0.2", "1", "5"):
        yield "lambda-" + lam, LAWS["neo-hookean"] + CA + ["mesh.subdivisions=2", "time.t_end=0.5",
                                                           "flow.viscosity_ratio=" + lam]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--bin", default=os.path.join(ROOT, "build", "bin"))
    p.add_argument("--out", default="/tmp/capsim-small-deformation")
    p.add_argument("--results", default=os.path.join(ROOT, "bench", "results"))
    args = p.parse_args()
    args.set, args.threads = [], 1
    rows = []
    for name, sets in cases():
        summary, out = run(args, name, sets)
        print(name, summary["status"], "%.1f s" % summary["_seconds"], summary["_cmd"], flush=True)
        for r in timeseries(out):
            rows.append({"case": name, "t": "%.6g" % r["t"], **{k: "%.7g" % r[k] for k in KEYS}})
    write_csv(os.path.join(args.results, "small-deformation.csv"), rows)


if __name__ == "__main__":
    main()
