"""One sweep point, the job of the generated Snakemake rule (docs/sweeps.md).

    run_point.py --capsim BIN --scene SCENE.toml --run RUN_DIR --marker DONE_FILE

Decides from the run folder what to do, then writes the done-marker only when the run's
summary.json says "completed" (summary.json exists from the first step and after failures,
so it cannot itself be the workflow's target):
  no run folder                                   capsim run SCENE --out RUN_DIR
  completed, same scene                           nothing (the marker only)
  interrupted or killed ("running"), checkpoint   capsim resume RUN_DIR
  not failed, a checkpoint, only t_end longer     capsim resume RUN_DIR --t-end T  ("extend")
  failed, no checkpoint, or another scene         capsim run SCENE --out RUN_DIR --force
Exit status 0 only with the marker written. Under Slurm it also leaves the job's outcome in
DIR/slurm/<job id>.status for the status command (post/slurm_status.py).
"""
import argparse
import json
import os
import signal
import subprocess
import sys
import tomllib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_folder import has_checkpoint, read_summary  # noqa: E402


def _run_scene(run_dir, capsim=None):
    """The run's scene.toml parsed, as `capsim check` of this build resolves it when capsim is
    given: a run written before a scene key existed then reads that key at its default, as
    `capsim resume` reads its checkpoint (orchestrator/scene/parameter_changes.cpp), so a build
    that only added keys does not rerun finished points. None when unreadable or refused."""
    path = os.path.join(run_dir, "scene.toml")
    try:
        if capsim is None:
            with open(path, "rb") as f:
                return tomllib.load(f)
        out = subprocess.run([capsim, "check", path], capture_output=True, text=True, timeout=120)
        return tomllib.loads(out.stdout) if out.returncode == 0 else None
    except (OSError, subprocess.SubprocessError, tomllib.TOMLDecodeError):
        return None


def _point_scene(scene):
    try:
        with open(scene, "rb") as f:
            return tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError):
        return None


def _same_scene(scene, run_dir, capsim=None):
    try:
        with open(scene) as a, open(os.path.join(run_dir, "scene.toml")) as b:
            if a.read() == b.read():
                return True
    except OSError:
        return False
    new = _point_scene(scene)
    return capsim is not None and new is not None and new == _run_scene(run_dir, capsim)


def _t_end(table):
    return table.get("time", {}).get("t_end")


def longer_t_end(scene, run_dir, capsim=None):
    """The new t_end when the point's scene differs from the run's only by a larger time.t_end
    (what `capsim resume --t-end` may change), else None. capsim: as in _run_scene."""
    new, old = _point_scene(scene), _run_scene(run_dir, capsim)
    if new is None or old is None:
        return None
    t_new, t_old = _t_end(new), _t_end(old)
    if not isinstance(t_new, (int, float)) or not isinstance(t_old, (int, float)) or t_new <= t_old:
        return None
    new["time"]["t_end"] = old["time"]["t_end"]
    return t_new if new == old else None


def plan(scene, run_dir, capsim=None):
    """(action, reason): action is "none", "run", "resume", "extend" or "force". With capsim,
    the run's scene is compared as this build resolves it (_run_scene)."""
    if not os.path.exists(run_dir):
        return "run", "new point"
    summary = read_summary(run_dir)
    if summary is None:
        return "force", "no summary.json"
    status = summary.get("status")
    if not _same_scene(scene, run_dir, capsim):
        t_end = longer_t_end(scene, run_dir, capsim)
        if t_end is not None and status != "failed" and has_checkpoint(run_dir):
            return "extend", f"{status}, t_end now {t_end}: resuming from its checkpoint"
        return "force", "the spec changed this point's scene"
    if status == "completed":
        return "none", "completed"
    if status in ("interrupted", "running") and has_checkpoint(run_dir):
        return "resume", f"{status}, resuming from its checkpoint"
    return "force", f"{status}: {summary.get('message', '')}".rstrip(": ")


def command(capsim, action, scene, run_dir):
    if action == "resume":
        return [capsim, "resume", run_dir, "--quiet"]
    if action == "extend":
        with open(scene, "rb") as f:
            t_end = _t_end(tomllib.load(f))
        return [capsim, "resume", run_dir, "--t-end", repr(float(t_end)), "--quiet"]
    cmd = [capsim, "run", scene, "--out", run_dir, "--quiet"]
    return cmd + ["--force"] if action == "force" else cmd


def _slurm_note(run_dir, ok):
    job = os.environ.get("SLURM_JOB_ID")
    if not job:
        return
    folder = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(run_dir))), "slurm")
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, f"{job}.status"), "w") as f:
        f.write("success\n" if ok else "failed\n")


def run_forwarding_signals(cmd):
    """Run cmd; SIGINT/SIGTERM sent to this job go on to capsim, which stops after its step
    (status "interrupted") and releases its run folder's lock before this job exits."""
    child = subprocess.Popen(cmd)

    def forward(signum, _frame):
        child.send_signal(signum)

    signal.signal(signal.SIGINT, forward)
    signal.signal(signal.SIGTERM, forward)
    return child.wait()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--capsim", required=True)
    ap.add_argument("--scene", required=True)
    ap.add_argument("--run", required=True)
    ap.add_argument("--marker", required=True)
    a = ap.parse_args()
    action, reason = plan(a.scene, a.run, a.capsim)
    print(f"capsim sweep: {os.path.basename(a.run)}: {reason}", flush=True)
    if action != "none":
        rc = run_forwarding_signals(command(a.capsim, action, a.scene, a.run))
        print(f"capsim sweep: {os.path.basename(a.run)}: capsim exited with {rc}", flush=True)
    summary = read_summary(a.run) or {}
    ok = summary.get("status") == "completed"
    if ok:
        os.makedirs(os.path.dirname(os.path.abspath(a.marker)), exist_ok=True)
        with open(a.marker, "w") as f:
            json.dump({"status": "completed", "wall_time_s": summary.get("wall_time_s")}, f)
            f.write("\n")
    else:
        print(f"capsim sweep: {os.path.basename(a.run)}: {summary.get('status', 'no summary')}: "
              f"{summary.get('message', '')}", file=sys.stderr, flush=True)
    _slurm_note(a.run, ok)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
