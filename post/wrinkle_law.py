"""The wrinkle law of seed §5.5 (Eq. 5.28): lambda_e / l = c sqrt(alpha) = c' K_b^(1/4), fitted to
the wrinkle rows that `capsim analyze wrinkles --json` made of capsim's runs (bench/results/
wrinkles-*.csv, written by bench/coupled/wrinkles.py), with its R^2 and confidence interval.

Pure Python (no numpy or scipy: Debian's python3 as `capsim identify` runs it). Used by
post/identify.py and bench/coupled/wrinkle_law.py; docs/identify.md, docs/validation.md "Wrinkles".
"""
import csv
import math

CONFIDENCE = 0.95  # the level of every interval reported (two-sided)


def bending_number(alpha, poisson=0.5):
    """K_b = M_b / (G_s l^2) of a homogeneous wall (seed Eq. 5.13 with 5.17-5.18):
    M_b = G (alpha l)^3 / (6 (1 - nu)) and G_s = G alpha l give K_b = alpha^2 / (6 (1 - nu))."""
    return alpha * alpha / (6.0 * (1.0 - poisson))


def _betacf(a, b, x):
    """Continued fraction of the regularized incomplete beta function (modified Lentz)."""
    tiny, qab, qap, qam = 1e-300, a + b, a + 1.0, a - 1.0
    c, d = 1.0, 1.0 - qab * x / qap
    d = 1.0 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 300):
        m2 = 2 * m
        for num in (m * (b - m) * x / ((qam + m2) * (a + m2)), -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))):
            d = 1.0 + num * d
            d = 1.0 / (d if abs(d) > tiny else tiny)
            c = 1.0 + num / c
            c = c if abs(c) > tiny else tiny
            h *= d * c
        if abs(d * c - 1.0) < 1e-15:
            break
    return h


def incomplete_beta(a, b, x):
    """I_x(a, b), the regularized incomplete beta function, 0 <= x <= 1."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    front = math.exp(math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log1p(-x))
    if x < (a + 1.0) / (a + b + 2.0):
        return front * _betacf(a, b, x) / a
    return 1.0 - front * _betacf(b, a, 1.0 - x) / b


def student_t_cdf(t, dof):
    """P(T <= t) of Student's t with dof degrees of freedom."""
    tail = 0.5 * incomplete_beta(0.5 * dof, 0.5, dof / (dof + t * t))
    return 1.0 - tail if t >= 0 else tail


def student_t_quantile(p, dof):
    """t such that P(T <= t) = p (bisection on the cdf, to 1e-12 relative)."""
    if not 0.0 < p < 1.0 or dof <= 0:
        raise ValueError(f"student_t_quantile: p = {p}, dof = {dof}")
    if p < 0.5:
        return -student_t_quantile(1.0 - p, dof)
    lo, hi = 0.0, 1.0
    while student_t_cdf(hi, dof) < p:
        lo, hi = hi, 2.0 * hi
    while hi - lo > 1e-12 * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if student_t_cdf(mid, dof) < p else (lo, mid)
    return 0.5 * (lo + hi)


class PowerFit:
    """y = c x^p fitted through the origin by least squares (p fixed): c, its standard error and
    two-sided CONFIDENCE interval (Student's t, n - 1 degrees of freedom), R^2 about the mean of y
    (1 - SS_res / SS_tot, the usual coefficient of determination; it can be < 0 for a poor
    through-origin model), and the range of x and y it was fitted on."""

    def __init__(self, x, y, power):
        if len(x) != len(y) or len(x) < 2:
            raise ValueError(f"a fit needs at least 2 points (got {len(x)})")
        if any(v <= 0 for v in x):
            raise ValueError("a power-law fit needs x > 0")
        self.power, self.n = power, len(x)
        f = [v**power for v in x]
        sff = sum(v * v for v in f)
        self.c = sum(fi * yi for fi, yi in zip(f, y)) / sff
        ss_res = sum((yi - self.c * fi) ** 2 for fi, yi in zip(f, y))
        mean = sum(y) / len(y)
        ss_tot = sum((yi - mean) ** 2 for yi in y)
        self.r2 = 1.0 - ss_res / ss_tot if ss_tot > 0 else float("nan")
        self.se = math.sqrt(ss_res / (self.n - 1) / sff)
        half = student_t_quantile(0.5 + 0.5 * CONFIDENCE, self.n - 1) * self.se
        self.ci = (self.c - half, self.c + half)
        self.x_range, self.y_range = (min(x), max(x)), (min(y), max(y))

    def as_dict(self, name):
        return {f"{name}": self.c, f"{name}_se": self.se, f"{name}_ci_low": self.ci[0], f"{name}_ci_high": self.ci[1],
                f"{name}_r2": self.r2, "n": self.n}


class ExponentFit:
    """y = k x^p with p free: least squares of log y on log x (the model of multiplicative errors),
    the exponent p, its standard error and two-sided CONFIDENCE interval (Student's t, n - 2
    degrees of freedom). Eq. 5.28 claims p = 1/2 for lambda_e(alpha); a fit of c with p fixed cannot
    tell a flatter law (a mesh-limited wavelength) from it, this can, given 3 points or more."""

    def __init__(self, x, y):
        if len(x) != len(y) or len(x) < 3:
            raise ValueError(f"a free exponent needs at least 3 points (got {len(x)})")
        if any(v <= 0 for v in x) or any(v <= 0 for v in y):
            raise ValueError("a free exponent needs x > 0 and y > 0")
        self.n = len(x)
        u, v = [math.log(a) for a in x], [math.log(b) for b in y]
        mu, mv = sum(u) / self.n, sum(v) / self.n
        suu = sum((a - mu) ** 2 for a in u)
        if suu <= 0:
            raise ValueError("a free exponent needs two different x")
        self.p = sum((a - mu) * (b - mv) for a, b in zip(u, v)) / suu
        self.k = math.exp(mv - self.p * mu)
        ss_res = sum((b - mv - self.p * (a - mu)) ** 2 for a, b in zip(u, v))
        self.se = math.sqrt(ss_res / (self.n - 2) / suu)
        half = student_t_quantile(0.5 + 0.5 * CONFIDENCE, self.n - 2) * self.se
        self.ci = (self.p - half, self.p + half)

    def as_dict(self, name):
        return {f"{name}": self.p, f"{name}_se": self.se, f"{name}_ci_low": self.ci[0], f"{name}_ci_high": self.ci[1],
                f"{name}_prefactor": self.k}


class WrinkleLaw:
    """Both forms of Eq. 5.28 fitted to the same rows: lambda_e = c sqrt(alpha) and
    lambda_e = c' K_b^(1/4), K_b from each row's alpha and the wall's Poisson ratio."""

    def __init__(self, rows, poisson=0.5):
        if len(rows) < 2:
            raise ValueError(f"the wrinkle law needs at least 2 wrinkled rows (got {len(rows)})")
        self.rows, self.poisson = rows, poisson
        alpha = [r["alpha"] for r in rows]
        lam = [r["lambda_e"] for r in rows]
        self.sqrt_alpha = PowerFit(alpha, lam, 0.5)
        self.kb = PowerFit([bending_number(a, poisson) for a in alpha], lam, 0.25)
        # the exponent itself, where three thicknesses or more allow it (None otherwise)
        self.exponent = ExponentFit(alpha, lam) if len(set(alpha)) >= 3 else None

    def alpha_of(self, lambda_e):
        """(alpha, alpha_low, alpha_high) from lambda_e / l by c's interval (a larger c: a thinner wall)."""
        f = self.sqrt_alpha
        return (lambda_e / f.c) ** 2, (lambda_e / f.ci[1]) ** 2, (lambda_e / f.ci[0]) ** 2 if f.ci[0] > 0 else math.inf

    def kb_of(self, lambda_e):
        """(K_b, low, high) from lambda_e / l by c''s interval."""
        f = self.kb
        return (lambda_e / f.c) ** 4, (lambda_e / f.ci[1]) ** 4, (lambda_e / f.ci[0]) ** 4 if f.ci[0] > 0 else math.inf


def read_wrinkle_rows(paths, flow=None, walls=None):
    """The wrinkled per-instant rows of bench/results/wrinkles-*.csv files (not their `mean` rows)
    as dicts: alpha (from the wall name shell-ALPHA[-...]), lambda_e, lambda_e_spectral (NaN where the
    file has none), s (subdivisions), time, dx,
    amplitude, source (file) and flow (the file's `flow` column, else 'hyperbolic' when the file
    name says so, else 'shear'). Membrane rows (no alpha) and rows not wrinkled are left out;
    walls, if given, keeps only those wall names (e.g. the variants with other laws or steps)."""
    out = []
    for path in paths:
        with open(path, newline="") as f:
            for row in csv.DictReader(f):
                if row["time"] == "mean" or not row["wall"].startswith("shell-") or row["wrinkled"] != "1":
                    continue
                if walls is not None and row["wall"] not in walls:
                    continue
                row_flow = row.get("flow") or ("hyperbolic" if "hyperbolic" in path else "shear")
                if flow is not None and row_flow != flow:
                    continue
                out.append({"alpha": float(row["wall"].split("-")[1]), "lambda_e": float(row["lambda_e"]),
                            "s": int(row["subdivisions"]), "time": float(row["time"]), "dx": float(row["dx"]),
                            "lambda_e_spectral": float(row.get("lambda_e_spectral") or "nan"),
                            "amplitude": float(row["amplitude"]), "wall": row["wall"], "flow": row_flow,
                            "capillary": float(row.get("capillary") or 0.1), "source": path})
    return out
