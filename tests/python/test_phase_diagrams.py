#!/usr/bin/python3
"""Verify that capsim's phase diagrams of seed chapters 6-7 (docs/validation.md, "Phase diagrams")
keep their regimes and transitions.

  test_phase_diagrams.py ci     (ctest phase_diagram_ci, about 1-2 min here): the CI-sized
      zeta0 = 90 deg diagram, scenes/sweep_fig610_c2sk_zeta90_ci.toml (4 points, P1 s = 2,
      gamma_dot t = 50), run through `capsim sweep`; every point must be in the regime the seed's
      text states for its Ca_s (tumbling below 0.25, swinging above 0.35, §6.3.1) and the
      transition must be located between the two middle points, overlapping the seed's 0.25-0.35.
  test_phase_diagrams.py slow   (ctest phase_diagrams, label slow: the committed specs' runs, the
      sum of their CSVs' wall_time_s): every spec of bench/coupled/phase_diagram.py SOURCES with a
      committed CSV is rerun through `capsim sweep --jobs 2` into CAPSIM_PHASE_DIR (default: a
      temporary folder; a folder holding the finished sweeps is only checked). Every committed
      point that ran to the spec's t_end must end the same way in the same regime, and each of the
      seed's statements about those points (phase_diagram.py SEED) must get the same capsim value
      and verdict: where capsim agrees with the seed that is the seed's regime, where it disagrees
      it is what capsim measured, named as such, so that a change of the answer is seen. Points
      the committed CSV has not run to t_end are run, and only reported.

Environment: CAPSIM_BIN_DIR (required), CAPSIM_SOURCE_DIR, CAPSIM_PHASE_DIR (optional),
CAPSIM_PHASE_ONLY (optional: comma-separated diagram names of phase_diagram.py SOURCES, the slow
test's subset, e.g. "fig610-c2sk-zeta90,fig610-c2sk-zeta0", whose specs run to their t_end).
"""
import os
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import sweeputil as su  # noqa: E402

sys.path.insert(0, os.path.join(su.SOURCE, "bench", "coupled"))
sys.path.insert(0, os.path.join(su.SOURCE, "post"))
import phase_diagram as pd  # noqa: E402
from sweep_spec import Spec  # noqa: E402
from sweep_summary import summary_table  # noqa: E402


def work_dir():
    d = os.environ.get("CAPSIM_PHASE_DIR")
    if d:
        os.makedirs(d, exist_ok=True)
        return d
    return tempfile.mkdtemp(prefix="capsim-phase-")


def swept_points(spec_name, out, where=None, timeout=600, jobs="1"):
    spec = os.path.join(su.SOURCE, "scenes", spec_name)
    rc, log = su.sweep(spec, out, "--jobs", jobs, timeout=timeout)
    assert rc in (0, 3), log  # 3: some point did not complete; the checks below name it
    header, rows = summary_table(Spec(spec), out)
    return pd.table_points(header, rows, where)


class CiDiagram(unittest.TestCase):
    """The zeta0 = 90 deg line at CI size: the start decides the plane (mirror symmetry keeps
    zeta = xi = 90 deg), so two periods after the first decide tumbling against swinging."""

    @classmethod
    def setUpClass(cls):
        su.require_snakemake()
        cls.pts = swept_points("sweep_fig610_c2sk_zeta90_ci.toml", os.path.join(work_dir(), "zeta90-ci"))

    def test_every_point_is_in_the_seeds_regime(self):
        self.assertEqual([p["flow.capillary"] for p in self.pts], [0.1, 0.2, 0.5, 1.0])
        for p in self.pts:
            self.assertEqual(p["status"], "completed", p["id"])
            seed = [r for lo, hi, r, _, _ in pd.SEED["fig610-c2sk-zeta90"]["regime"]
                    if pd.within(p["flow.capillary"], lo, hi)]
            self.assertEqual(len(seed), 1, p["id"])
            self.assertIn(p["regime"], seed[0], f"{p['id']}: {p['regime_reason']}")

    def test_the_transition_lies_where_the_seed_puts_it(self):
        b = pd.bracket(self.pts, "tumbling", "swinging")
        self.assertEqual(b, (0.2, 0.5))
        rows = pd.compare("fig610-c2sk-zeta90", self.pts)
        verdicts = {r[1]: r[5] for r in rows if r[1] == "transition"}
        self.assertEqual(verdicts, {"transition": "agrees"})

    def test_the_axis_stays_in_the_shear_plane(self):
        # The symmetry the short runs rely on: zeta_max and the mean zeta are the in-plane 90 deg
        # (89.999 deg measured at every point), no tilt towards the vorticity axis grows.
        for p in self.pts:
            self.assertGreater(p["zeta_max_deg"], 89.9, p["id"])
            self.assertGreater(p["zeta_mean_deg"], 89.9, p["id"])


class CommittedDiagrams(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        su.require_snakemake()
        cls.dir = work_dir()
        cls.rerun = {}
        only = [n for n in os.environ.get("CAPSIM_PHASE_ONLY", "").split(",") if n]
        unknown = set(only) - set(pd.SOURCES)
        assert not unknown, f"CAPSIM_PHASE_ONLY: no such diagram {sorted(unknown)} (known: {sorted(pd.SOURCES)})"
        for name, (spec, csv_name, where) in pd.SOURCES.items():
            if os.path.isfile(pd.results(csv_name)) and (not only or name in only):
                cls.rerun[name] = swept_points(spec, os.path.join(cls.dir, csv_name), where,
                                               timeout=48 * 3600, jobs="2")

    def test_every_point_and_statement_keeps_its_committed_answer(self):
        self.assertTrue(self.rerun, "no committed diagram (bench/results/phase-*.csv)")
        for name, pts in self.rerun.items():
            spec = Spec(os.path.join(su.SOURCE, "scenes", pd.SOURCES[name][0]))
            t_end = float(spec.fixed.get("time.t_end", 0))
            # The committed points that ran to the spec's end: a rerun must repeat them.
            full = {p["id"]: p for p in pd.points(name) if p["status"] in ("completed", "failed") and p["t"] == t_end}
            again = {p["id"]: p for p in pts if p["id"] in full}
            for pid, p in full.items():
                with self.subTest(diagram=name, point=pid):
                    self.assertEqual((again[pid]["status"], again[pid].get("regime")), (p["status"], p.get("regime")))
            # Every statement of the seed's text over those points: the committed verdict again
            # (where capsim disagrees with the seed, that is what capsim measured, named so).
            for was, now in zip(pd.compare(name, list(full.values())), pd.compare(name, list(again.values()))):
                with self.subTest(diagram=name, statement=was[2]):
                    self.assertEqual(now[4:], was[4:], "agrees with the seed" if was[5] == "agrees" else
                                     f"capsim's measured answer ({was[5]} beside the seed)")
            for p in pts:
                if p["id"] not in full:
                    print(f"{name}: {p['id']}: {p['status']} at {p.get('t')}, {p.get('regime')} (not committed at t_end)")


if __name__ == "__main__":
    mode = sys.argv.pop(1) if len(sys.argv) > 1 else "ci"
    suite = unittest.TestLoader().loadTestsFromTestCase({"ci": CiDiagram, "slow": CommittedDiagrams}[mode])
    sys.exit(0 if unittest.TextTestRunner(verbosity=2).run(suite).wasSuccessful() else 1)
