"""Helpers for the sweep and plot tests: the capsim binary, specs in a temporary folder,
sweeps run as process groups (so a test can kill one whole), skips where a tool is missing."""

import os
import subprocess
import sys

SOURCE = os.environ.get("CAPSIM_SOURCE_DIR", os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
SKIP = 77  # CTest SKIP_RETURN_CODE


def capsim():
    d = os.environ.get("CAPSIM_BIN_DIR")
    if not d:
        sys.exit("CAPSIM_BIN_DIR is not set (the build tree's bin/ folder with capsim, capsim-fluid, capsim-shell)")
    return os.path.join(d, "capsim")


def require_snakemake():
    """Snakemake is a test-path package (scripts/setup.sh --test): under CI its absence fails."""
    r = subprocess.run(["/usr/bin/python3", "-c", "import snakemake"], capture_output=True)
    if r.returncode == 0:
        return
    msg = "Debian's snakemake is not installed for /usr/bin/python3 (scripts/setup.sh --test installs it)"
    if os.environ.get("CI") == "true":
        sys.exit("FAIL under CI: " + msg)
    print("SKIP: " + msg)
    sys.exit(SKIP)


# Coarse and short: 162 nodes, γ̇t = 6, a checkpoint every 0.5, one thread per server.
# time.tolerance pinned to the old default 1e-4: the mesh-tied default (1e-2 at s = 2) makes a
# point 2x shorter, which narrowed the window in which the tests catch a sweep mid-way.
COARSE = """\
"mesh.subdivisions" = 2
"time.t_end" = 6.0
"time.tolerance" = 1e-4
"output.checkpoint_every" = 0.5
"solvers.threads" = 1
"""


def failing_pair(endpoint):
    """Spec body of two short points, the second failing: its fluid server, `endpoint`, does not
    answer (nothing listens there) within 1 s."""
    return f"""\
[[points]]
"flow.capillary" = 0.2
[[points]]
"flow.capillary" = 0.3
"solvers.fluid" = "{endpoint}"
[set]
"solvers.timeout_s" = 1.0
"solvers.retries" = 1
""" + COARSE.replace("6.0", "1.0")


def free_port():
    import socket
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def write_spec(folder, body, name="spec.toml"):
    path = os.path.join(folder, name)
    with open(path, "w") as f:
        f.write(f'scene = "{os.path.join(SOURCE, "scenes", "default.toml")}"\n' + body)
    return path


def sweep(spec, out, *extra, timeout=300):
    """Run `capsim sweep` to its end: (exit status, stdout + stderr)."""
    r = subprocess.run([capsim(), "sweep", spec, "--out", out, *extra], capture_output=True, text=True,
                       timeout=timeout)
    return r.returncode, r.stdout + r.stderr


def start_sweep(spec, out, *extra):
    """`capsim sweep` in its own session (pgid = pid), output to out.log beside it."""
    with open(out + ".log", "w") as log:
        return subprocess.Popen([capsim(), "sweep", spec, "--out", out, *extra], stdout=log,
                                stderr=subprocess.STDOUT, start_new_session=True)


def plan_lines(output):
    """{id: action} from the plan `capsim sweep` prints ("  ACTION  ID  (reason)")."""
    plan = {}
    for line in output.splitlines():
        parts = line.split()
        if line.startswith("  ") and len(parts) >= 2 and parts[0] in ("run", "resume", "extend", "force", "marker"):
            plan[parts[1]] = parts[0]
    return plan


def read_csv(path):
    import csv
    with open(path, newline="") as f:
        return list(csv.reader(f))


def _children():
    """{ppid: [pid, ...]} of every process now."""
    kids = {}
    for name in os.listdir("/proc"):
        if name.isdigit():
            try:
                with open(f"/proc/{name}/stat") as f:
                    ppid = int(f.read().rsplit(")", 1)[1].split()[1])
            except (OSError, ValueError, IndexError):
                continue
            kids.setdefault(ppid, []).append(int(name))
    return kids


def kill_tree(pid):
    """SIGKILL pid and every descendant at once, as a crash or an OOM kill of the whole sweep
    would: the tree is frozen (SIGSTOP) until no new process appears, then killed."""
    import signal
    frozen = set()
    while True:
        kids = _children()
        tree, todo = set(), [pid]
        while todo:
            p = todo.pop()
            if p not in tree:
                tree.add(p)
                todo += kids.get(p, [])
        new = tree - frozen
        if not new:
            break
        for p in new:
            try:
                os.kill(p, signal.SIGSTOP)
            except ProcessLookupError:
                pass
        frozen |= new
    for p in frozen:
        try:
            os.kill(p, signal.SIGKILL)
        except ProcessLookupError:
            pass
