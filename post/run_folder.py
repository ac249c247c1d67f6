"""Reading a capsim run folder (docs/outputs.md): summary.json, timeseries.csv, scene.toml.

Readers never fail on a folder a killed run left behind: a missing or half-written
summary.json reads as None, a last timeseries row without its newline is skipped.
"""
import csv
import json
import os
import tomllib


def read_summary(run_dir):
    """summary.json as a dict, or None when absent or unreadable."""
    try:
        with open(os.path.join(run_dir, "summary.json")) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def read_scene(run_dir):
    """The resolved scene.toml of a run as nested dicts, or {} when absent."""
    try:
        with open(os.path.join(run_dir, "scene.toml"), "rb") as f:
            return tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError):
        return {}


def has_checkpoint(run_dir):
    folder = os.path.join(run_dir, "checkpoints")
    return os.path.isdir(folder) and any(n.endswith(".ckpt") for n in os.listdir(folder))


def read_timeseries(run_dir):
    """(header, rows) of timeseries.csv; rows are lists of strings, complete lines only."""
    with open(os.path.join(run_dir, "timeseries.csv"), newline="") as f:
        text = f.read()
    if not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
    table = list(csv.reader(text.splitlines()))
    if not table:
        raise ValueError(f"{run_dir}/timeseries.csv is empty")
    return table[0], table[1:]


def scene_title(scene, fallback):
    """A short name of the scene for figure titles: shape, law, flow, Ca_s."""
    try:
        cap, wall, flow = scene["capsule"], scene["wall"], scene["flow"]
        shape = cap["shape"]
        if shape == "spheroid":
            shape += f" a/b={cap.get('aspect_ratio')} ζ0={cap.get('orientation_deg')}°"
        return f"{shape}, {wall['law']} {wall['model']}, {flow['kind']} Ca_s={flow['capillary']}"
    except (KeyError, TypeError):
        return fallback
