"""capsim sweep SPEC.toml --out DIR [--jobs N] [--engine local|slurm] [--dry-run] [--verbose]

Run by `capsim sweep` (orchestrator/cli/main.cpp) with Debian's /usr/bin/python3, as a process
named capsim-sweep. Expands SPEC into points (post/sweep_spec.py) and resolves each point's
scene with `capsim check` before anything is written (a refused spec leaves no trace; --dry-run
prints the plan and writes nothing), then writes DIR/scenes/<id>.toml, DIR/points.json and
DIR/Snakefile, has Snakemake bring every point's done-marker up to date, and writes
DIR/summary.csv. The terminal gets one line per point started and finished, with the points
done / total and an ETA (post/sweep_progress.py); Snakemake's own output goes to
DIR/snakemake.log (--verbose shows it too). A second sweep on DIR runs only what is missing,
failed or interrupted (post/run_point.py decides run, resume or restart per point).
Exit status: 0 every point completed, 1 bad spec or folder, 3 some point not completed,
130 stopped by a signal. docs/sweeps.md.
"""
import argparse
import fcntl
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_point import plan  # noqa: E402
from sweep_progress import Progress  # noqa: E402
from sweep_spec import Spec, SpecError  # noqa: E402
from sweep_summary import write_summary_csv  # noqa: E402
import sweep_workflow  # noqa: E402

PYTHON = "/usr/bin/python3"


def write_if_changed(path, text):
    """Keep the file (and its mtime, which Snakemake reads) when the text is the same."""
    try:
        with open(path) as f:
            if f.read() == text:
                return False
    except OSError:
        pass
    with open(path + ".tmp", "w") as f:
        f.write(text)
    os.replace(path + ".tmp", path)
    return True


def resolve_scene(capsim, spec, point):
    """The point's scene, resolved by `capsim check` (a bad key or value names itself)."""
    cmd = [capsim, "check", spec.scene] + [a for s in point.set_arguments() for a in ("--set", s)]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise SpecError(f"point {point.id}: {r.stderr.strip()}")
    return r.stdout


def resolve_all(spec, capsim):
    """{id: resolved scene text} of every point; a bad key or value raises SpecError before
    anything is written."""
    scenes = {}
    for p in spec.points:
        if "solvers.threads" not in p.overrides:
            p.overrides["solvers.threads"] = 1
        scenes[p.id] = resolve_scene(capsim, spec, p)
    return scenes


def prepare(spec, sweep_dir, capsim, scenes):
    for sub in ("scenes", "runs", "done", "slurm"):
        os.makedirs(os.path.join(sweep_dir, sub), exist_ok=True)
    points = []
    for p in spec.points:
        threads = max(1, int(p.overrides["solvers.threads"]))
        write_if_changed(os.path.join(sweep_dir, "scenes", p.id + ".toml"), scenes[p.id])
        points.append({"id": p.id, "values": p.values, "threads": threads})
    meta = {"spec": spec.path, "title": spec.title, "scene": spec.scene, "keys": spec.keys, "points": points}
    write_if_changed(os.path.join(sweep_dir, "points.json"), json.dumps(meta, indent=1) + "\n")
    write_if_changed(os.path.join(sweep_dir, "Snakefile"), sweep_workflow.snakefile_text(spec.path, PYTHON, capsim, spec.sbatch_args))


def _same_text(path, text):
    try:
        with open(path) as f:
            return f.read() == text
    except OSError:
        return False


def pending(spec, sweep_dir, scenes, dry_run=False, capsim=None):
    """[(id, action, reason)] of the points not done. Done: a done-marker no older than the
    point's scene file and a completed run of that scene; a stale marker is removed so that
    Snakemake and this plan agree (with dry_run nothing is removed or written: the resolved
    scenes are judged from a temporary folder)."""
    out = []
    with tempfile.TemporaryDirectory(prefix="capsim-sweep-plan-") as tmp:
        for p in spec.points:
            marker = os.path.join(sweep_dir, "done", p.id)
            scene = os.path.join(sweep_dir, "scenes", p.id + ".toml")
            rewritten = not _same_text(scene, scenes[p.id])
            if dry_run and rewritten:  # what prepare() would write
                scene = os.path.join(tmp, p.id + ".toml")
                with open(scene, "w") as f:
                    f.write(scenes[p.id])
            action, reason = plan(scene, os.path.join(sweep_dir, "runs", p.id), capsim)
            if os.path.exists(marker):
                if action == "none" and not rewritten and os.path.getmtime(marker) >= os.path.getmtime(scene):
                    continue
                if not dry_run:
                    os.remove(marker)
            out.append((p.id, "marker" if action == "none" else action, reason))
    return out


def check_folder(sweep_dir):
    """DIR must be absent, empty or a sweep folder (points.json or .capsim-sweep.lock in it), as
    `capsim run --out` refuses a foreign folder: a sweep writes scenes/, runs/, done/ into it."""
    if not os.path.isdir(sweep_dir):
        if os.path.exists(sweep_dir):
            raise SpecError(f"--out {sweep_dir}: exists and is not a folder")
        return
    names = set(os.listdir(sweep_dir))
    if names and not names & {"points.json", ".capsim-sweep.lock"}:
        raise SpecError(f"--out {sweep_dir}: a folder that is not a sweep folder (no points.json); "
                        "give an absent or empty folder")


def lock_folder(sweep_dir):
    """Hold DIR/.capsim-sweep.lock for this process's life; refuse a second live sweep."""
    f = open(os.path.join(sweep_dir, ".capsim-sweep.lock"), "a+")
    try:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        f.seek(0)
        raise SpecError(f"{sweep_dir}: another capsim sweep is running on it (pid {f.read().strip() or '?'})")
    f.truncate(0)
    f.write(f"{os.getpid()}\n")
    f.flush()
    return f


def _interrupt_with_parent():
    """In the Snakemake child, before exec: SIGINT when capsim sweep dies (PR_SET_PDEATHSIG)."""
    import ctypes
    ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGINT)


def _copy_output(pipe, log, echo):
    """Snakemake's output into DIR/snakemake.log (and onto the terminal with --verbose)."""
    for line in iter(pipe.readline, b""):
        log.write(line)
        log.flush()
        if echo:
            sys.stdout.buffer.write(line)
            sys.stdout.flush()


def run_snakemake(cmd, lock, log_path, progress, verbose):
    """Run snakemake in a process group of its own and return its exit status. SIGINT or SIGTERM
    to capsim sweep become SIGINT to that whole group, as Ctrl-C on a terminal would: Snakemake
    stops scheduling (and scancels its Slurm jobs), and each local point's capsim stops after its
    step with status "interrupted", resumable. (SIGTERM to Snakemake alone would wait for the
    running points to finish.) Snakemake inherits the sweep's lock: should capsim sweep itself be
    killed (SIGKILL), Snakemake gets SIGINT, starts no further point, and the folder stays locked
    until it and its running points have ended."""
    log = open(log_path, "ab")
    log.write(f"==== {time.strftime('%Y-%m-%d %H:%M:%S')} {' '.join(cmd)}\n".encode())
    stopped, group = [], []

    def forward(signum, _frame):
        stopped.append(signum)
        try:
            if group:
                os.killpg(group[0], signal.SIGINT)
        except ProcessLookupError:
            pass

    # Before the child exists: a signal while Snakemake starts is kept and passed on below, not
    # Python's default death (exit 143 with Snakemake left to its parent-death signal).
    signal.signal(signal.SIGINT, forward)
    signal.signal(signal.SIGTERM, forward)
    child = subprocess.Popen(cmd, start_new_session=True, pass_fds=(lock.fileno(),), preexec_fn=_interrupt_with_parent,
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
    group.append(child.pid)
    if stopped:
        forward(stopped[-1], None)
    copier = threading.Thread(target=_copy_output, args=(child.stdout, log, verbose), daemon=True)
    copier.start()
    while child.poll() is None:
        progress.poll()
        time.sleep(0.1)
    rc = child.returncode
    if stopped:
        _wait_for_group(child.pid, 120)
    copier.join(5)
    log.close()
    progress.poll()
    return 130 if stopped else rc


def _wait_for_group(pgid, timeout_s):
    """Until every process of the group (the points' capsim runs and servers) has ended, so that
    when capsim sweep exits its run folders are unlocked and their summary.json final."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            return
        time.sleep(0.1)


def parse_args():
    ap = argparse.ArgumentParser(prog="capsim sweep", description="run a grid of scenes (docs/sweeps.md)")
    ap.add_argument("spec")
    ap.add_argument("--out", required=True)
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--engine", choices=["local", "slurm"], default="local")
    ap.add_argument("--dry-run", action="store_true")
    ap.add_argument("--verbose", action="store_true", help="show Snakemake's output (always in DIR/snakemake.log)")
    ap.add_argument("--capsim", required=True, help="the capsim executable the points run with")
    a = ap.parse_args()
    if a.jobs < 1:
        ap.error(f"--jobs {a.jobs}: must be at least 1")
    return a


def require_snakemake():
    import importlib.util
    if importlib.util.find_spec("snakemake") is None:
        raise SpecError(f"Snakemake is not installed for {PYTHON} (Debian package snakemake: "
                        "scripts/setup.sh --sweep installs it)")


def name_process(name):
    """`ps` and `top` show NAME, not python3 (capsim execs this script with argv[0] = NAME;
    PR_SET_NAME = 15 sets the name of the process itself)."""
    import ctypes
    try:
        ctypes.CDLL(None).prctl(15, name.encode()[:15], 0, 0, 0)
    except (OSError, AttributeError):
        pass


def main():
    a = parse_args()
    name_process("capsim-sweep")
    require_snakemake()
    sweep_dir = os.path.abspath(a.out)
    spec = Spec(a.spec)
    check_folder(sweep_dir)
    capsim = os.path.abspath(a.capsim)
    scenes = resolve_all(spec, capsim)  # a refused point stops the sweep before anything is written
    if a.dry_run:
        todo = pending(spec, sweep_dir, scenes, dry_run=True, capsim=capsim)
        print(f"capsim sweep: {len(spec.points)} points, {len(spec.points) - len(todo)} done, {len(todo)} to run "
              "(dry run: nothing written)")
        for pid, action, reason in todo:
            print(f"  {action:7s} {pid}  ({reason})")
        return 0
    os.makedirs(sweep_dir, exist_ok=True)
    lock = lock_folder(sweep_dir)  # held until exit (and by Snakemake while it runs)
    prepare(spec, sweep_dir, capsim, scenes)
    todo = pending(spec, sweep_dir, scenes, capsim=capsim)
    print(f"capsim sweep: {len(spec.points)} points, {len(spec.points) - len(todo)} done, {len(todo)} to run"
          f"{'' if a.verbose else '; Snakemake log: ' + os.path.join(sweep_dir, 'snakemake.log')}", flush=True)
    for pid, action, reason in todo:
        print(f"  {action:7s} {pid}  ({reason})")
    # an interrupted point's message names the way on: rerun this sweep (orchestrator/stepping/run.cpp)
    os.environ["CAPSIM_SWEEP_COMMAND"] = f"capsim sweep {a.spec} --out {a.out}"
    base = sweep_workflow.base_command(PYTHON, sweep_dir)
    rc = 0
    if todo:
        # a killed sweep's Snakemake lock: safe to lift, this process holds the sweep's own lock
        locks = os.path.join(sweep_dir, ".snakemake", "locks")
        if os.path.isdir(locks) and os.listdir(locks):
            subprocess.run(base + ["--unlock", "--quiet"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        cmd = sweep_workflow.run_command(PYTHON, sweep_dir, a.engine, a.jobs)
        progress = Progress(sweep_dir, todo, {p.id: p.values for p in spec.points}, len(spec.points), a.jobs)
        rc = run_snakemake(cmd, lock, os.path.join(sweep_dir, "snakemake.log"), progress, a.verbose)
    path, rows = write_summary_csv(spec, sweep_dir)
    status_col = 1 + len(spec.keys)
    bad = [r[0] + ": " + r[status_col] for r in rows if r[status_col] != "completed"]
    print(f"capsim sweep: {len(rows) - len(bad)}/{len(rows)} completed; {path}")
    for line in bad:
        print(f"  not completed: {line}")
    if rc == 130:
        return 130
    return 3 if bad else 0


if __name__ == "__main__":
    signal.signal(signal.SIGPIPE, signal.SIG_DFL)  # `capsim sweep … --dry-run | head` ends quietly
    try:
        sys.exit(main())
    except SpecError as e:
        print(f"capsim sweep: {e}", file=sys.stderr)
        sys.exit(1)
