"""Snakemake's --cluster-status command for `capsim sweep --engine slurm` (docs/sweeps.md).

    slurm_status.py SWEEP_DIR JOBID      prints running, success or failed

Asks the controller (`scontrol show job`), which knows a job until MinJobAge after its end and
needs no accounting database (sacct does: without slurmdbd it fails). A job the controller has
forgotten is read from SWEEP_DIR/slurm/JOBID.status, the outcome post/run_point.py wrote inside
the job; a job that ended without writing one failed. An unreachable controller reads as
running: Snakemake asks again.
"""
import os
import re
import subprocess
import sys

RUNNING = {"PENDING", "CONFIGURING", "RUNNING", "COMPLETING", "SUSPENDED", "REQUEUED", "REQUEUE_HOLD",
           "REQUEUE_FED", "RESIZING", "SIGNALING", "STAGE_OUT", "RESV_DEL_HOLD", "STOPPED"}


def job_state(jobid):
    """The controller's JobState, "" when it no longer knows the job, None when unreachable."""
    r = subprocess.run(["scontrol", "show", "job", "-o", jobid], capture_output=True, text=True)
    if r.returncode == 0:
        m = re.search(r"\bJobState=(\S+)", r.stdout)
        return m.group(1) if m else None
    return "" if "Invalid job id" in r.stderr else None


def status(sweep_dir, jobid):
    state = job_state(jobid)
    if state is None or state in RUNNING:
        return "running"
    if state == "COMPLETED":
        return "success"
    if state:
        return "failed"
    try:
        with open(os.path.join(sweep_dir, "slurm", f"{jobid}.status")) as f:
            return "success" if f.read().strip() == "success" else "failed"
    except OSError:
        return "failed"


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: slurm_status.py SWEEP_DIR JOBID")
    print(status(sys.argv[1], sys.argv[2].split(";")[0]))
