"""Figures of one run folder (timeseries.csv): each a PNG in DIR/plots/ and a CSV beside it
holding exactly the columns it draws, copied as the run wrote them.

Dimensionless units of docs/architecture.md: times in 1/γ̇, lengths in ℓ, tensions in μγ̇ℓ,
energies in μγ̇ℓ³ (G_s = 1/Ca_s).
"""
import math

from run_folder import read_timeseries

T_LABEL = "γ̇t (time, units of 1/γ̇)"

# name: (columns after t, y labels, one panel per column?)
RUN_FIGURES = [
    ("deformation", ["Dxy", "theta_deg"], ["Taylor parameter Dxy (–)", "inclination θ (degrees)"], True),
    ("taylor", ["D12", "D13", "D23"], ["Taylor parameters Dij (–)"], False),
    ("energy", ["energy"], ["elastic energy E (μγ̇ℓ³)"], False),
    ("tension", ["tension_min", "tension_max"], ["principal tension (μγ̇ℓ)"], False),
    ("volume_error", ["volume_error"], ["|V − V0| / V0 (–)"], False),
    ("angles", ["zeta_deg", "xi_deg"], ["ζ: revolution axis to e_z (degrees)", "ξ: initial apex to e_z (degrees)"], True),
]
TIP = ["tip_x", "tip_y", "tip_z"]


def _values(column):
    out = []
    for v in column:
        try:
            out.append(float(v))
        except ValueError:
            out.append(math.nan)
    return out


def run_figures(run_dir):
    """[(name, header, rows, draw)]: draw(fig, title) fills a matplotlib figure."""
    header, rows = read_timeseries(run_dir)
    col = {name: i for i, name in enumerate(header)}
    figures = []
    for name, cols, labels, panels in RUN_FIGURES:
        if not all(c in col for c in ["t"] + cols):
            continue
        picked = [[r[col[c]] for c in ["t"] + cols] for r in rows]
        figures.append((name, ["t"] + cols, picked, _line_drawer(cols, labels, panels, picked)))
    if all(c in col for c in ["t"] + TIP):
        picked = [[r[col[c]] for c in ["t"] + TIP] for r in rows]
        figures.append(("tip", ["t"] + TIP, picked, _tip_drawer(picked)))
    return figures


def _line_drawer(cols, labels, panels, rows):
    t = _values([r[0] for r in rows])
    ys = [_values([r[i + 1] for r in rows]) for i in range(len(cols))]

    def draw(fig, title):
        axes = fig.subplots(len(cols), 1, sharex=True) if panels else [fig.subplots()]
        for i, (c, y) in enumerate(zip(cols, ys)):
            ax = axes[i] if panels else axes[0]
            if c == "volume_error":
                ax.semilogy(t, [abs(v) if v != 0 else math.nan for v in y], label=c)
            else:
                ax.plot(t, y, label=c)
            if panels or i == 0:
                ax.set_ylabel(labels[i] if panels else labels[0])
            ax.grid(True, alpha=0.3)
        if not panels and len(cols) > 1:
            axes[0].legend()
        axes[-1].set_xlabel(T_LABEL)
        fig.suptitle(title)

    return draw


def _tip_drawer(rows):
    x, y, z = (_values([r[i] for r in rows]) for i in (1, 2, 3))

    def draw(fig, title):
        ax_xy, ax_xz = fig.subplots(1, 2)
        for ax, b, name in ((ax_xy, y, "y"), (ax_xz, z, "z")):
            ax.plot(x, b)
            ax.plot(x[:1], b[:1], "o", label="start")
            ax.set_xlabel("tip x (units of ℓ)")
            ax.set_ylabel(f"tip {name} (units of ℓ)")
            ax.set_title(f"x{name} plane")
            ax.set_aspect("equal", adjustable="datalim")
            ax.grid(True, alpha=0.3)
        ax_xy.legend()
        fig.suptitle(title + "\ntrajectory of the revolution axis' tip")

    return draw
