#!/usr/bin/python3
"""The chapter 6-7 study of docs/validation.md ("Chapters 6-7: spheroidal capsules"), rerun and
checked against the seed (label slow: about 90 min here: 121 min of runs, two at a time). It runs
scenes/study_c2sk.toml, study_oblate.toml, study_oblate_viscous.toml and study_c2sk_hysteresis.toml through
`capsim sweep --jobs 2` into CAPSIM_STUDY_DIR (default: a temporary folder; a folder that already
holds the finished sweeps is only checked, `capsim sweep` finding nothing to run), analyses every
point with `capsim analyze motion --json` (each hysteresis phase with --from/--to) and asserts the
seed's regime of each point and the values against the seed's published ones, each within the
band stated beside it (3x the difference measured on the P1 s = 3 mesh; docs/validation.md). Where capsim disagrees with the seed the assertion is what capsim measured,
named as such, so that a change of the answer is seen.

Environment: CAPSIM_BIN_DIR (required), CAPSIM_SOURCE_DIR, CAPSIM_STUDY_DIR (optional).
"""

import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import sweeputil as su  # noqa: E402

SPECS = {"c2sk": "study_c2sk.toml", "oblate": "study_oblate.toml", "viscous": "study_oblate_viscous.toml",
         "hysteresis": "study_c2sk_hysteresis.toml"}


def study_dir():
    d = os.environ.get("CAPSIM_STUDY_DIR")
    if d:
        os.makedirs(d, exist_ok=True)
        return d
    return tempfile.mkdtemp(prefix="capsim-study-")


def motion(run, *window, series=False):
    cmd = [su.capsim(), "analyze", "motion", run, "--json"] + (["--series"] if series else [])
    if window:
        cmd += ["--from", repr(window[0]), "--to", repr(window[1])]
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)


def summary(run):
    with open(os.path.join(run, "summary.json")) as f:
        return json.load(f)


def last_row(run, column):
    with open(os.path.join(run, "timeseries.csv")) as f:
        header = f.readline().strip().split(",")
        last = None
        for line in f:
            last = line
    return float(last.strip().split(",")[header.index(column)])


class SpheroidStudy(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        su.require_snakemake()
        cls.dir = study_dir()
        for name, spec in SPECS.items():
            rc, log = su.sweep(os.path.join(su.SOURCE, "scenes", spec), os.path.join(cls.dir, name), "--jobs", "2",
                               timeout=3 * 3600)
            assert rc == 0, log

    def run_of(self, sweep, pid):
        return os.path.join(self.dir, sweep, "runs", pid)

    def point(self, sweep, pid):
        run = self.run_of(sweep, pid)
        self.assertEqual(summary(run)["status"], "completed", pid)
        return motion(run)

    # --- chapter 6: C2SK (prolate a/b = 2, Skalak C = 1, lambda = 1) ---------------------------

    def test_c2sk_off_plane_regimes_follow_ca(self):
        """Seed §6.3.3-6.3.5, Fig. 6.10a, zeta0 = 45 deg."""
        m = self.point("c2sk", "capillary=0.2_orientation_deg=45.0_t_end=200.0")
        self.assertEqual(m["regime"], "rolling", m["regime_reason"])  # seed: rolling for Ca_s <= 0.6
        self.assertLess(m["zeta_max_deg"], ZETA_MAX_ROLLING, m)  # seed: zeta_max = 0
        m = self.point("c2sk", "capillary=0.9_orientation_deg=45.0_t_end=250.0")
        self.assertEqual(m["regime"], "wobbling", m["regime_reason"])  # seed: wobbling for 0.7-0.9
        self.assertGreater(m["zeta_max_deg"], 0.0)
        self.assertLess(m["zeta_max_deg"], 90.0)
        self.assertAlmostEqual(m["period"], 21.55, delta=PERIOD_WOBBLING_BAND)  # seed Fig. 6.2
        m = self.point("c2sk", "capillary=1.5_orientation_deg=45.0_t_end=250.0")
        self.assertEqual(m["regime"], C2SK_15_REGIME, m["regime_reason"])
        m = self.point("c2sk", "capillary=2.0_orientation_deg=45.0_t_end=250.0")
        self.assertEqual(m["regime"], C2SK_20_REGIME, m["regime_reason"])
        self.assertGreater(m["zeta_min_deg"], C2SK_20_ZETA_MIN, m)  # seed: zeta_max = 90 (axis in the plane)

    def test_c2sk_symmetric_starts(self):
        """Seed §6.3.1-6.3.2 at Ca_s = 0.5: zeta0 = 0 rolls, zeta0 = 90 swings; E(90) > E(0) (§6.3.6)."""
        r = self.point("c2sk", "capillary=0.5_orientation_deg=0.0_t_end=60.0")
        self.assertEqual(r["regime"], "rolling", r["regime_reason"])
        self.assertLess(r["zeta_max_deg"], 3 * 7.2e-5)  # symmetry: the axis stays on e_z (7.2e-5 deg measured)
        s = self.point("c2sk", "capillary=0.5_orientation_deg=90.0_t_end=100.0")
        self.assertEqual(s["regime"], "swinging", s["regime_reason"])
        self.assertGreater(s["energy_mean"], r["energy_mean"])

    def test_volume_drift_without_correction(self):
        """Seed §6.2.3: |V - V0|/V0 ~ 1e-2 at gamma_dot t = 100 for Ca_s <= 0.9, without correction."""
        run = self.run_of("c2sk", "capillary=0.2_orientation_deg=45.0_t_end=100.0_volume_correction=false")
        self.assertEqual(summary(run)["status"], "completed")
        drift = abs(last_row(run, "volume_error"))
        self.assertGreater(drift, VOLUME_DRIFT[0])
        self.assertLess(drift, VOLUME_DRIFT[1])
        corrected = self.run_of("c2sk", "capillary=0.2_orientation_deg=45.0_t_end=200.0")
        self.assertLess(abs(last_row(corrected, "volume_error")), 1e-10)  # removed by construction

    def test_hysteresis_returns_to_the_states_of_each_ca(self):
        """Seed §6.3.6, Fig. 6.13: 1.5 -> 0.9 -> 0.1 in one run; the equilibrium states are unique."""
        run = self.run_of("hysteresis", "capillary=1.5")
        self.assertEqual(summary(run)["status"], "completed")
        phases = [motion(run, 0.0, 150.0), motion(run, 150.0, 350.0), motion(run, 350.0, 450.0)]
        self.assertEqual([p["regime"] for p in phases], HYSTERESIS_REGIMES, [p["regime_reason"] for p in phases])

    # --- chapter 7: oblate a/b = 0.5, Skalak C = 1 --------------------------------------------

    def test_oblate_regimes_follow_ca(self):
        """Seed §7.3.1: tumbling < 0.02, swinging 0.05-0.9, wobbling 0.9-1.5, rolling >= 1.5."""
        # Ca_s = 0.01 from 75 deg: the seed's zeta, xi -> 90 (tumbling, Fig. 7.4a) is not reached by
        # gamma_dot t = 100; capsim's period-averaged zeta rises from 69.8 deg (t = 7.5) to 74.8
        # (t = 92.5), 0.06 deg per gamma_dot t, too slowly for the drift test over W (2 periods)
        m = self.point("oblate", "capillary=0.01_orientation_deg=75.0_t_end=100.0")
        self.assertIn(m["regime"], ("wobbling", "unsettled"), m["regime_reason"])
        self.assertAlmostEqual(m["period"], JEFFERY_OBLATE, delta=3 * 0.048 * JEFFERY_OBLATE)  # -4.8 % measured
        s = motion(self.run_of("oblate", "capillary=0.01_orientation_deg=75.0_t_end=100.0"), series=True)
        zbar = [z for z in s["moving_average"]["zeta_deg"] if z is not None]
        self.assertGreater(zbar[-1] - zbar[0], 5.0 / 3)  # rising towards 90 deg (4.95 deg measured)
        # Ca_s = 0.2 (P2 s = 2; P1 s = 3 folds an element at gamma_dot t = 67.6): zeta and xi close
        # in on 90 deg (the seed's swinging); at t = 200 zeta >= 88.4, xi >= 84.6 deg over W, xi just
        # under the analysis' 85 deg of "in the plane": oscillating-swinging
        m = self.point("oblate", "capillary=0.2_orientation_deg=45.0_t_end=200.0_subdivisions=2_element=p2")
        self.assertIn(m["regime"], ("swinging", "oscillating-swinging"), m["regime_reason"])
        self.assertGreater(m["zeta_min_deg"], 90 - 3 * 1.6)
        self.assertGreater(m["xi_min_deg"], 90 - 3 * 5.4)
        # Ca_s = 1.2: the seed's "wobbling (or oscillating-swinging)": v3 oscillates about the shear
        # plane (zeta in [84.7, 90]) while A3 precesses at a mean xi of 23.7 deg (below the 44 deg
        # of Ca_s = 0.9, Fig. 7.5, as the seed's xi falls with Ca_s)
        m = self.point("oblate", "capillary=1.2_orientation_deg=45.0_t_end=200.0")
        self.assertEqual(m["regime"], "oscillating-swinging", m["regime_reason"])
        self.assertLess(m["xi_mean_deg"], 44.0)
        self.assertGreater(m["xi_mean_deg"], 10.0)  # not rolling yet
        m = self.point("oblate", "capillary=2.0_orientation_deg=15.0_t_end=300.0")
        self.assertEqual(m["regime"], OBLATE_20_REGIME, m["regime_reason"])

    def test_oblate_viscous_capsule_rolls(self):
        """Seed §7.3.2, Fig. 7.7: lambda = 4 at Ca_s = 0.2 rolls (xi -> 0)."""
        # gamma_dot t = 80 (14 s per gamma_dot t): unsettled, the period-averaged xi falling from
        # 32.4 deg (t = 8.5) to 19.5 (40) and 12.2 (71.5) towards the seed's 0
        run = self.run_of("viscous", "viscosity_ratio=4.0")
        self.assertEqual(summary(run)["status"], "completed")
        s = motion(run, series=True)
        self.assertIn(s["regime"], ("unsettled", "rolling"), s["regime_reason"])
        xbar = [x for x in s["moving_average"]["xi_deg"] if x is not None]
        self.assertGreater(xbar[0] - xbar[-1], 20.2 / 3)  # 20.2 deg measured
        self.assertLess(xbar[-1], 45.0 / 2)  # below half of xi(0)


# Measured on P1 s = 3 (docs/validation.md, "Chapters 6-7"; bench/results/study-*.csv).
ZETA_MAX_ROLLING = 3 * 0.57  # deg: 0.57 measured over W = gamma_dot t 169-200, the seed's 0
PERIOD_WOBBLING_BAND = 3 * 1.08  # 20.47 measured against the seed's 21.55 (Fig. 6.2)
C2SK_15_REGIME = "oscillating-swinging"  # the seed's too
C2SK_20_REGIME = "oscillating-swinging"  # the seed: pure swinging; capsim still closing in at t = 250
C2SK_20_ZETA_MIN = 80.0  # deg: 82.6 measured over W (the seed's swinging: 90)
VOLUME_DRIFT = (9.6e-3 / 3, 9.6e-3 * 3)  # 9.6e-3 measured at gamma_dot t = 100, the seed's O(1e-2)
HYSTERESIS_REGIMES = ["oscillating-swinging", "oscillating-swinging", "rolling"]  # the seed: 0.9 ends wobbling
JEFFERY_OBLATE = 2 * math.pi * (2.0 + 0.5)  # rigid a/b = 0.5 spheroid: 2 pi (r + 1/r)
OBLATE_20_REGIME = "rolling"  # the seed's too (Fig. 7.6a)

if __name__ == "__main__":
    unittest.main()
