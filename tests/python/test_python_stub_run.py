#!/usr/bin/python3
"""Verify that a whole `capsim run` completes with its fluid side served by a Python stub written from protocol/capsim.proto alone, and that the capsule follows the exact planar hyperbolic map.

The stub (stub_fluid_server.py) answers v = v∞(x) on tcp://127.0.0.1:PORT; the wall is the real
capsim-shell, spawned by capsim, with wall_physics = "zero-load". The unit icosphere is then
carried by x' = (x, -y, 0), i.e. mapped affinely to the ellipsoid (e^t, e^-t, 1).

Environment: CAPSIM_BIN_DIR (required), CAPSIM_PY_GEN_DIR (optional). Run with /usr/bin/python3.
"""

import csv
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import capsim_client  # noqa: E402
import testutil  # noqa: E402

DT, T_END, EVERY = 0.01, 0.5, 0.1

SCENE = """\
# written by test_python_stub_run.py
[mesh]
base = "icosahedron"
subdivisions = 2

[flow]
kind = "hyperbolic"

[time]
integrator = "rk2"
dt = {dt}
t_end = {t_end}
volume_correction = false  # keep the exact discrete RK2 map of the affine flow

[output]
every = {every}
shape_measure = "flat"  # an affine map carries the inscribed polyhedron exactly

[solvers]
fluid = "{endpoint}"
fluid_model = "free-flow"
wall_physics = "zero-load"
threads = 1
timeout_s = 20
retries = 2
"""


class PythonStubRunTest(unittest.TestCase):
    summary = None       # summary.json of the run (test_2)
    # Each test has a stub of its own, so that they pass in any order and alone.
    @classmethod
    def setUpClass(cls):
        cls.gen_tmp = tempfile.mkdtemp(prefix="capsim_pystub_gen_")
        cls.gen = os.environ.get("CAPSIM_PY_GEN_DIR") or os.path.join(cls.gen_tmp, "gen")
        cls.pb = capsim_client.load_pb(cls.gen)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.gen_tmp, ignore_errors=True)

    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="capsim_pystub_")
        self.endpoint = "tcp://127.0.0.1:%d" % testutil.free_port()
        self.stub = testutil.Server([sys.executable, os.path.join(HERE, "stub_fluid_server.py"),
                                     "--bind", self.endpoint, "--gen-dir", self.gen],
                                    os.path.join(self.tmp, "stub.log"))
        self.stub.wait_ready(self.endpoint)

    def tearDown(self):
        self.stub.kill()
        shutil.rmtree(self.tmp, ignore_errors=True)

    def test_stub_speaks_the_protocol(self):
        """The stub itself honours the contract, so the run below tests capsim against it."""
        pb = self.pb
        with capsim_client.Client(self.endpoint, timeout_ms=5000) as c:
            pong = c.ping()
            self.assertEqual(pong.protocol_version, 1)
            self.assertEqual(pong.server, "capsim-fluid-python-stub")
            for frames in ([b"\xff" * 16], [b""], [b"a", b"b"]):
                self.assertEqual(c.raw(frames).error.code, pb.Error.BAD_MESSAGE)
            r = c.request("s", check=False, version=2, ping=pb.Ping())
            self.assertEqual(r.error.code, pb.Error.VERSION_MISMATCH)
            X, T = capsim_client.icosphere(1)
            r = c.fluid_evaluate("nobody", 0.0, X, X, check=False)
            self.assertEqual(r.error.code, pb.Error.NO_SESSION)
            c.fluid_setup("s", X, T, flow=pb.FlowSpec.HYPERBOLIC)
            res = c.fluid_evaluate("s", 0.0, X, [0.0] * len(X))
            self.assertEqual(list(res.velocities), capsim_client.background_velocity(pb.FlowSpec.HYPERBOLIC, X))
            self.assertEqual(c.fluid_evaluate("s", 0.0, X[:-1], X, check=False).error.code, pb.Error.BAD_ARGUMENT)
            Y = list(X)
            Y[4] = float("nan")
            self.assertEqual(c.fluid_evaluate("s", 0.0, Y, X, check=False).error.code, pb.Error.BAD_ARGUMENT)
            self.assertEqual(c.ping().server, "capsim-fluid-python-stub")

    def test_stub_refuses_hostile_values(self):
        """Hostile setups are BAD_ARGUMENT and a non-finite velocity NUMERICAL_FAILURE."""
        pb = self.pb
        X, T = capsim_client.icosphere(1)
        with capsim_client.Client(self.endpoint, timeout_ms=5000) as c:
            def setup(sid="h", **options):
                fs = pb.FluidSetup(mesh=c.mesh(X, T), flow=pb.FlowSpec(kind=pb.FlowSpec.SHEAR), model=pb.FREE_FLOW)
                for k, v in options.items():
                    setattr(fs.options, k, v)
                return c.request(sid, check=False, fluid_setup=fs)
            for sid, options, field in (("x" * 257, {}, "session_id"),
                                        ("h", {"method": 42}, "fluid_setup.options.method"),
                                        ("h", {"tolerance": 1e-300}, "tolerance"),
                                        ("h", {"max_iterations": 2 ** 31 - 1}, "max_iterations")):
                r = setup(sid, **options)
                self.assertEqual(r.error.code, pb.Error.BAD_ARGUMENT, (field, r))
                self.assertIn(field, r.error.message)
                self.assertEqual(c.ping().server, "capsim-fluid-python-stub")
            # v = U (1 − (y² + z²)/R²) overflows for R = 1e-160 (R² = 1e-320).
            fs = pb.FluidSetup(mesh=c.mesh(X, T), model=pb.FREE_FLOW,
                               flow=pb.FlowSpec(kind=pb.FlowSpec.POISEUILLE, centerline_velocity=1, tube_radius=1e-160))
            self.assertTrue(c.request("p", fluid_setup=fs).HasField("ack"))
            r = c.fluid_evaluate("p", 0.0, X, [0.0] * len(X), check=False)
            self.assertEqual(r.error.code, pb.Error.NUMERICAL_FAILURE, r)
            self.assertIn("fluid_result.velocities", r.error.message)
            self.assertEqual(c.ping().server, "capsim-fluid-python-stub")

    def test_capsim_run_through_the_stub(self):
        out = os.path.join(self.tmp, "out")
        scene = os.path.join(self.tmp, "scene.toml")
        with open(scene, "w") as f:
            f.write(SCENE.format(dt=DT, t_end=T_END, every=EVERY, endpoint=self.endpoint))
        capsim = os.path.join(testutil.bin_dir(), "capsim")
        p = subprocess.run([capsim, "run", scene, "--out", out, "--quiet"], stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, timeout=100)
        text = p.stdout.decode(errors="replace")
        self.assertEqual(p.returncode, 0, "capsim run failed:\n%s\nstub log:\n%s" % (text, self.stub.log_text()))

        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
        self.assertEqual(summary["status"], "completed", summary)
        self.assertAlmostEqual(summary["t"], T_END, delta=1e-9)
        self.assertEqual(summary["steps"], round(T_END / DT))

        with open(os.path.join(out, "timeseries.csv")) as f:
            rows = list(csv.DictReader(f))
        for col in ("t", "Dxy", "theta_deg", "D12", "D13", "D23", "L1", "L2", "L3", "volume", "volume_error",
                    "area", "energy", "tension_min", "tension_max"):
            self.assertIn(col, rows[0], "timeseries.csv lacks the contract column " + col)
        times = [float(r["t"]) for r in rows]
        want_times = [k * EVERY for k in range(round(T_END / EVERY) + 1)]
        self.assertEqual(len(times), len(want_times), times)
        for t, w in zip(times, want_times):
            self.assertAlmostEqual(t, w, delta=1e-9)

        # Why these tolerances. Free flow moves every node by x' = (x, -y, 0), so the mesh at
        # time t is the affine image F(t)·X0 of the reference mesh, F = diag(e^t, e^-t, 1). The
        # second-moment tensor of the enclosed polyhedron transforms exactly, M = det F · F M0 Fᵀ,
        # and M0 of the subdivided icosphere is isotropic (icosahedral symmetry), so the
        # equivalent ellipsoid has semi-axes ∝ (e^t, e^-t, 1) and Dxy = tanh t with NO spatial
        # discretisation error. What remains is RK2 (Heun): per step x ← (1+h+h²/2)x and
        # y ← (1-h+h²/2)y, so after n = t/h steps Dxy_n = (aⁿ - bⁿ)/(aⁿ + bⁿ) exactly, which
        # differs from tanh t by ≈ sech²t · t h²/6 ≤ 1e-5 here. We check:
        #   * |Dxy - Dxy_n| ≤ 1e-12 (the discrete map itself: only round-off left; the CSV
        #     carries 17 significant digits and we observe ~2e-15),
        #   * |Dxy - tanh t| ≤ 2e-5 (the 1e-3 is met with a wide margin), and
        #   * the volume error: det of the step map is ab = 1 + h⁴/4, i.e. ≈ n h⁴/4 ≈ 1e-7.
        h = DT
        a, b = 1 + h + h * h / 2, 1 - h + h * h / 2
        worst_discrete = worst_exact = 0.0
        for r in rows:
            t, dxy = float(r["t"]), float(r["Dxy"])
            n = round(t / h)
            discrete = (a ** n - b ** n) / (a ** n + b ** n)
            worst_discrete = max(worst_discrete, abs(dxy - discrete))
            worst_exact = max(worst_exact, abs(dxy - math.tanh(t)))
            self.assertLessEqual(abs(dxy - math.tanh(t)), 1e-3, "t=%g Dxy=%r tanh=%r" % (t, dxy, math.tanh(t)))
            self.assertLessEqual(abs(dxy - math.tanh(t)), 2e-5, "t=%g Dxy=%r tanh=%r" % (t, dxy, math.tanh(t)))
            self.assertLessEqual(abs(dxy - discrete), 1e-12, "t=%g Dxy=%r RK2 map=%r" % (t, dxy, discrete))
            self.assertLessEqual(abs(float(r["volume_error"])), 1e-6, r)
            self.assertEqual(float(r["energy"]), 0.0, "a zero-load wall has no energy")
        print("\nrows %d; max |Dxy - RK2 map| = %.3g; max |Dxy - tanh t| = %.3g"
              % (len(rows), worst_discrete, worst_exact), file=sys.stderr)
        # Shut the stub down: every fluid evaluation of the run went through it, and nothing else did
        with capsim_client.Client(self.endpoint, timeout_ms=5000) as c:
            self.assertTrue(c.shutdown().HasField("ack"))
        self.assertEqual(self.stub.wait(10), 0, self.stub.log_text())
        line = [ln for ln in self.stub.log_text().splitlines() if ln.startswith("served ")][-1]
        served = {k: int(v) for k, v in (kv.split("=") for kv in line[len("served "):].split(", "))}
        self.assertEqual(served.get("fluid_evaluate", 0), summary["fluid_evaluations"], served)



if __name__ == "__main__":
    unittest.main(verbosity=2)
