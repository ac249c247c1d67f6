"""DIR/summary.csv of a sweep: one row per point, in the spec's order.

Columns: id, the varied scene keys, status, message, t, steps, wall_time_s, the motion
analysis of summary.json (regime, period, zeta_max_deg, ... — only those some point has), then
steady_<column> for every steady mean of summary.json. A point without a run reads "not-run".
"""
import csv
import io
import os

from run_folder import read_summary

MOTION_KEYS = ["regime", "regime_reason", "period", "zeta_max_deg", "zeta_mean_deg", "xi_mean_deg",
               "energy_mean", "tau_zeta", "tau_xi"]
RUN_KEYS = ["status", "message", "t", "steps", "wall_time_s"]


def _cell(value):
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def summary_table(spec, sweep_dir):
    """(header, rows) with every value already formatted."""
    summaries = [read_summary(os.path.join(sweep_dir, "runs", p.id)) or {} for p in spec.points]
    motion = [k for k in MOTION_KEYS if any(k in s for s in summaries)]
    steady = []
    for s in summaries:
        steady += [k for k in s.get("steady", {}) if k not in steady]
    header = ["id"] + spec.keys + RUN_KEYS + motion + [f"steady_{k}" for k in steady]
    rows = []
    for p, s in zip(spec.points, summaries):
        row = [p.id] + [_cell(p.values.get(k)) for k in spec.keys]
        row += [_cell(s.get("status", "not-run"))] + [_cell(s.get(k)) for k in RUN_KEYS[1:]]
        row += [_cell(s.get(k)) for k in motion]
        row += [_cell(s.get("steady", {}).get(k)) for k in steady]
        rows.append(row)
    return header, rows


def write_summary_csv(spec, sweep_dir):
    """Write DIR/summary.csv atomically; return (path, rows)."""
    header, rows = summary_table(spec, sweep_dir)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    w.writerows(rows)
    path = os.path.join(sweep_dir, "summary.csv")
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(buf.getvalue())
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    return path, rows
