"""A one-node Slurm cluster on this machine for the tests: munged, slurmctld and slurmd started
as root with a private key, socket, ports and spool in a temporary folder (SLURM_CONF points
the clients at it; nothing in /etc is read or changed). No accounting database (no slurmdbd):
sacct does not work on it, scontrol does."""

import os
import shutil
import signal
import socket
import subprocess
import time

DAEMONS = ("munged", "slurmctld", "slurmd", "mungekey", "sbatch", "scontrol")


class ClusterUnavailable(Exception):
    """Slurm cannot start here (not root, packages missing, a daemon refused)."""


def _which(name):
    for d in ("/usr/sbin", "/usr/bin", "/sbin", "/bin"):
        if os.access(os.path.join(d, name), os.X_OK):
            return os.path.join(d, name)
    return None


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _node_line():
    r = subprocess.run([_which("slurmd"), "-C"], capture_output=True, text=True)
    line = r.stdout.splitlines()[0] if r.returncode == 0 and r.stdout else ""
    if not line.startswith("NodeName="):
        raise ClusterUnavailable(f"slurmd -C did not describe this node: {r.stdout}{r.stderr}")
    return line


CONF = """\
ClusterName=capsimtest
SlurmctldHost={host}(127.0.0.1)
SlurmctldPort={ctld_port}
SlurmdPort={slurmd_port}
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={d}/munge.socket
SlurmUser=root
SlurmdUser=root
StateSaveLocation={d}/state
SlurmdSpoolDir={d}/spool
SlurmctldPidFile={d}/slurmctld.pid
SlurmdPidFile={d}/slurmd.pid
SlurmctldLogFile={d}/slurmctld.log
SlurmdLogFile={d}/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
{node} NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=capsim Nodes=ALL Default=YES MaxTime=INFINITE State=UP
"""


class Cluster:
    def __init__(self, folder):
        self.dir = folder
        self.env = dict(os.environ, SLURM_CONF=os.path.join(folder, "slurm.conf"))

    def start(self, timeout_s=60):
        if os.geteuid() != 0:
            raise ClusterUnavailable("starting slurmctld/slurmd needs root")
        missing = [n for n in DAEMONS if not _which(n)]
        if missing:
            raise ClusterUnavailable(f"not installed: {', '.join(missing)} (Debian slurm-wlm, munge; scripts/setup.sh --test)")
        d = self.dir
        for sub in ("state", "spool"):
            os.makedirs(os.path.join(d, sub), exist_ok=True)
        self._run([_which("mungekey"), "--create", f"--keyfile={d}/munge.key"])
        os.chmod(f"{d}/munge.key", 0o600)
        self._run([_which("munged"), f"--key-file={d}/munge.key", f"--socket={d}/munge.socket",
                   f"--pid-file={d}/munged.pid", f"--log-file={d}/munged.log", f"--seed-file={d}/munge.seed", "--force"])
        host = socket.gethostname().split(".")[0]
        with open(self.env["SLURM_CONF"], "w") as f:
            f.write(CONF.format(host=host, d=d, ctld_port=_free_port(), slurmd_port=_free_port(), node=_node_line()))
        self._run([_which("slurmctld"), "-f", self.env["SLURM_CONF"]])
        self._run([_which("slurmd"), "-f", self.env["SLURM_CONF"]])
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            r = subprocess.run(["sinfo", "-h", "-o", "%T"], capture_output=True, text=True, env=self.env)
            if r.returncode == 0 and r.stdout.strip() == "idle":
                return
            time.sleep(0.5)
        raise ClusterUnavailable(f"the node did not come up idle within {timeout_s} s:\n{self.logs()}")

    def _run(self, argv):
        r = subprocess.run(argv, capture_output=True, text=True, env=self.env)
        if r.returncode != 0:
            raise ClusterUnavailable(f"{' '.join(argv)} failed ({r.returncode}): {r.stdout}{r.stderr}\n{self.logs()}")

    def logs(self):
        out = []
        for name in ("munged.log", "slurmctld.log", "slurmd.log"):
            try:
                with open(os.path.join(self.dir, name)) as f:
                    out.append(f"--- {name}\n" + f.read()[-2000:])
            except OSError:
                pass
        return "\n".join(out)

    def job_state(self, jobid):
        r = subprocess.run(["scontrol", "show", "job", "-o", str(jobid)], capture_output=True, text=True, env=self.env)
        for word in r.stdout.split():
            if word.startswith("JobState="):
                return word.split("=", 1)[1]
        return None

    def stop(self):
        """End the three daemons this cluster started (by their pid files), then remove its folder."""
        for name in ("slurmd.pid", "slurmctld.pid", "munged.pid"):
            try:
                with open(os.path.join(self.dir, name)) as f:
                    pid = int(f.read().split()[0])
                os.kill(pid, signal.SIGTERM)
                for _ in range(50):
                    os.kill(pid, 0)
                    time.sleep(0.1)
                os.kill(pid, signal.SIGKILL)
            except (OSError, ValueError, IndexError):
                pass
        shutil.rmtree(self.dir, ignore_errors=True)
