#!/usr/bin/python3
"""Verify that a sweep plans a point from what its run folder holds as this build reads it
(post/run_point.py plan): a finished run written by a build that lacked a newer scene key (one
that only adds keys at their defaults, as parameter_changes.cpp lets `capsim resume` read) is not
rerun from scratch, and is extended from its checkpoint when only t_end grew, while a run whose
scene differs in any value still is; without the capsim binary the comparison is by text, as
before. These are the cases that made every committed phase-diagram sweep look changed after the
rigid-wall keys landed (docs/sweeps.md).

Environment: CAPSIM_BIN_DIR (required), CAPSIM_SOURCE_DIR.
"""
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import sweeputil as su  # noqa: E402

sys.path.insert(0, os.path.join(su.SOURCE, "post"))
from run_point import plan  # noqa: E402


def resolved(*sets):
    cmd = [su.capsim(), "check", os.path.join(su.SOURCE, "scenes", "default.toml")]
    for s in sets:
        cmd += ["--set", s]
    return subprocess.run(cmd, capture_output=True, text=True, check=True).stdout


def without_table(text, table):
    """The scene as a build without the [table] keys wrote it."""
    out = re.sub(rf"^\[{table}\]\n(?:[^\[\n].*\n|\n)*", "", text, flags=re.M)
    assert f"[{table}]" in text and f"[{table}]" not in out, "the scene has no such table to drop"
    return out


class SweepPlan(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="capsim-plan-")

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def folders(self, point_text, run_text, status="completed", checkpoint=False):
        scene, run = os.path.join(self.tmp, "point.toml"), os.path.join(self.tmp, "run")
        os.makedirs(os.path.join(run, "checkpoints"), exist_ok=True)
        with open(scene, "w") as f:
            f.write(point_text)
        with open(os.path.join(run, "scene.toml"), "w") as f:
            f.write(run_text)
        with open(os.path.join(run, "summary.json"), "w") as f:
            json.dump({"status": status}, f)
        if checkpoint:
            open(os.path.join(run, "checkpoints", "t0001.ckpt"), "w").close()
        return scene, run

    def test_a_run_without_a_newer_key_at_its_default_is_the_same_point(self):
        now = resolved()
        scene, run = self.folders(now, without_table(now, "walls"))
        self.assertEqual(plan(scene, run, su.capsim())[0], "none")
        self.assertEqual(plan(scene, run)[0], "force")  # by text alone it looked changed

    def test_only_a_longer_t_end_extends_such_a_run(self):
        old = without_table(resolved("time.t_end=2"), "walls")
        scene, run = self.folders(resolved("time.t_end=4"), old, checkpoint=True)
        self.assertEqual(plan(scene, run, su.capsim())[0], "extend")

    def test_a_changed_value_still_reruns_it(self):
        scene, run = self.folders(resolved("flow.capillary=0.2"), without_table(resolved(), "walls"))
        self.assertEqual(plan(scene, run, su.capsim())[0], "force")
        # a newer key away from its default is another scene too
        scene, run = self.folders(resolved("walls.length=9"), without_table(resolved(), "walls"))
        self.assertEqual(plan(scene, run, su.capsim())[0], "force")

    def test_a_run_scene_this_build_refuses_is_rerun(self):
        scene, run = self.folders(resolved(), resolved().replace("[flow]", "[flow]\nno_such_key = 1", 1))
        self.assertEqual(plan(scene, run, su.capsim())[0], "force")


if __name__ == "__main__":
    unittest.main(verbosity=2)
