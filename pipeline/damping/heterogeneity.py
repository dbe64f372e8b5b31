"""Do the damping sources of one DOF agree?  A meta-analysis heterogeneity test on forces.

Each source predicts a damping force F_i(v) = L_i v + Q_i v² over the speed range the
sources have in common.  At each speed of a grid over that range the predictions are
compared with their own uncertainty σ_i(v) by Cochran's Q (Cochran 1954, "The combination
of estimates from different experiments", Biometrics 10:101–129)::

    w_i = 1/σ_i²,   F̄ = Σ w_i F_i / Σ w_i,   Q = Σ w_i (F_i − F̄)²,

which is χ²-distributed with k − 1 degrees of freedom when the k sources measure the same
force.  The Birge ratio R_B = √(Q/(k − 1)) (Birge 1932, "The calculation of errors by the
method of least squares", Phys. Rev. 40:207–227) is the factor by which the stated
uncertainties would have to grow to explain the spread (≈ 1 for agreeing sources), and
I² = max(0, (Q − (k − 1))/Q) (Higgins & Thompson 2002) the share of the spread that is
between sources rather than within them.

σ_i(v): the 95 % half-widths of the source's coefficients (fits with residuals, pool Monte
Carlo) combined in quadrature at v — their covariance is not kept, and for a fit through the
origin the two estimates are negatively correlated, so this overstates σ and the test errs
towards "agree" — or a published fit's RMSE; a stated floor (percent of the force, 95 %)
is added in quadrature so that a source without any uncertainty (a published fit) and a
source whose synthetic fit has none still enter with a finite weight.

The test is made at two speeds, the middle and the top of the common range: a force curve
through the origin has two coefficients, so two speeds fix it.  The worse of the two is
reported and its p-value compared with α/2 (Bonferroni over the two).  The lowest speeds are
left out on purpose: there the linear terms alone decide, forces are a fraction of a newton,
and a relative floor would turn any two linear terms into a "disagreement".  The outlying source is the one with the
largest leave-one-out standardised residual z_i = (F_i − F̄₋ᵢ)/√(σ_i² + 1/Σ_{j≠i} w_j);
with two sources which one is off cannot be told, and none is named.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import special

Z95 = 1.959963984540054           # two-sided 95 % normal quantile
DEFAULT_FLOOR_PERCENT = 5.0       # every force known to ±5 % at best (95 %)
DEFAULT_ALPHA = 0.05


@dataclass(frozen=True)
class Disagreement:
    """The result of :func:`disagreement` for one DOF (forces in N or N m)."""
    statistic: str
    n_sources: int
    flagged: bool | None                  # None: not tested (one source, no common range)
    q: float | None = None
    dof: int | None = None
    p_value: float | None = None
    birge_ratio: float | None = None
    i_squared: float | None = None
    speed: float | None = None            # where the test is worst [m/s | rad/s]
    common_range: tuple[float, float] | None = None
    forces: dict | None = None            # name → (F, σ) at that speed
    outlier: str | None = None
    outlier_z: float | None = None
    birge_without_outlier: float | None = None
    note: str = ""

    def as_block(self) -> dict:
        out = {"statistic": self.statistic, "n_sources": self.n_sources,
               "flagged": self.flagged, "note": self.note}
        if self.q is not None:
            out.update({
                "q": self.q, "degrees_of_freedom": self.dof, "p_value": self.p_value,
                "birge_ratio": self.birge_ratio, "i_squared": self.i_squared,
                "worst_speed": self.speed, "common_speed_range": list(self.common_range),
                "forces_at_worst_speed": {n: {"force": f, "sigma": s}
                                          for n, (f, s) in self.forces.items()},
                "outlier": self.outlier, "outlier_z": self.outlier_z,
                "birge_ratio_without_outlier": self.birge_without_outlier})
        return out


def force_sigma(source, v: np.ndarray, floor_percent: float) -> tuple[np.ndarray, np.ndarray]:
    """Predicted force F(v) and its standard uncertainty σ(v) of one source.

    Parameters
    ----------
    source : SourceSummary
        Positive D entries [N s/m, N s²/m²] (or rotational), its ``ci95`` per term, ``rmse``.
    v : array
        Speeds [m/s or rad/s], positive.
    floor_percent : float
        Least 95 % uncertainty of any force, percent of the force.
    """
    v = np.asarray(v, float)
    f = source.linear * v + source.quadratic * v * v
    half = [0.0 if ci is None else 0.5 * (ci[1] - ci[0]) for ci in source.ci95]
    data95 = np.hypot(half[0] * v, half[1] * v * v)
    if not any(half) and getattr(source, "rmse", None):
        data95 = np.full_like(v, Z95 * float(source.rmse))   # scatter of a published fit
    sigma = np.hypot(data95, floor_percent / 100.0 * np.abs(f)) / Z95
    # a source predicting no force with no uncertainty (every term zero) still gets a weight:
    # 1 µN, far below anything measured
    return f, np.maximum(sigma, 1e-6)


def common_range(sources) -> tuple[float, float] | None:
    """The speeds every source with a stated range covers (None when they do not overlap)."""
    ranges = [s.speed_range for s in sources if s.speed_range is not None]
    if not ranges:
        return None
    lo, hi = max(r[0] for r in ranges), min(r[1] for r in ranges)
    return (lo, hi) if hi > max(lo, 0.0) else None


def cochran(f: np.ndarray, sigma: np.ndarray, axis: int = 0):
    """Cochran's Q, the inverse-variance mean and Σw along ``axis`` (sources)."""
    w = 1.0 / sigma ** 2
    mean = (w * f).sum(axis) / w.sum(axis)
    q = (w * (f - np.expand_dims(mean, axis)) ** 2).sum(axis)
    return q, mean, w.sum(axis)


def disagreement(sources, floor_percent: float = DEFAULT_FLOOR_PERCENT,
                 alpha: float = DEFAULT_ALPHA) -> Disagreement:
    """Cochran's Q / Birge ratio of the sources' forces over their common speed range.

    Parameters
    ----------
    sources : list of SourceSummary
        The DOF's sources (weights are ignored: the test asks whether they agree, not how
        much each counts in the nominal).
    floor_percent : float
        Least 95 % uncertainty of a predicted force [%] (see the module docstring).
    alpha : float
        Significance level; the worse speed's p-value is compared with α/2.
    """
    name = "Cochran's Q on predicted forces (Birge ratio, I^2)"
    k = len(sources)
    if k < 2:
        return Disagreement(name, k, None, note="one source: spread not measured")
    rng = common_range(sources)
    if rng is None:
        return Disagreement(name, k, None, note="the sources' speed ranges do not overlap: "
                                                "agreement not tested")
    v = np.array([0.5 * (max(rng[0], 0.0) + rng[1]), rng[1]])
    fs = np.array([force_sigma(s, v, floor_percent) for s in sources])    # (k, 2, n)
    f, sig = fs[:, 0], fs[:, 1]
    q, _, _ = cochran(f, sig)
    j = int(np.argmax(q))
    dof = k - 1
    p = float(special.chdtrc(dof, q[j]))            # chi-square survival function
    birge = float(np.sqrt(q[j] / dof))
    i2 = float(max(0.0, (q[j] - dof) / q[j])) if q[j] > 0 else 0.0
    flagged = bool(p < alpha / 2)
    forces = {s.name: (float(f[i, j]), float(sig[i, j])) for i, s in enumerate(sources)}
    outlier = z_out = birge_wo = None
    if k >= 3:
        z = np.empty(k)
        for i in range(k):
            rest = np.arange(k) != i
            _, mean, wsum = cochran(f[rest, j], sig[rest, j])
            z[i] = (f[i, j] - mean) / np.sqrt(sig[i, j] ** 2 + 1.0 / wsum)
        i_out = int(np.argmax(np.abs(z)))
        rest = np.arange(k) != i_out
        q_wo, _, _ = cochran(f[rest, j], sig[rest, j])
        birge_wo = float(np.sqrt(q_wo / (k - 2))) if k > 2 else None
        z_out = float(z[i_out])
        if flagged:
            outlier = sources[i_out].name
    if not flagged:
        note = (f"the sources agree within their uncertainty (Birge ratio {birge:.3g}, "
                f"p = {p:.3g})")
    elif outlier is not None:
        note = (f"the sources disagree (Birge ratio {birge:.3g}, p = {p:.2g} at "
                f"{v[j]:.3g}); outlying source: {outlier} (z = {z_out:+.3g}; without it the "
                f"Birge ratio is {birge_wo:.3g})")
    else:
        note = (f"the two sources disagree (Birge ratio {birge:.3g}, p = {p:.2g} at "
                f"{v[j]:.3g}); with two sources which one is off cannot be told")
    return Disagreement(name, k, flagged, float(q[j]), dof, p, birge, i2, float(v[j]), rng,
                        forces, outlier, z_out, birge_wo, note)
