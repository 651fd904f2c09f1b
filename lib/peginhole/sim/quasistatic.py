"""Quasi-static mechanics of a rigid round peg in a round hole (Whitney 1982, after Simunovic).

D. E. Whitney, "Quasi-static assembly of compliantly supported rigid parts", ASME J. Dyn.
Sys., Meas., Control 104 (1982) 65-77. The formulas below are derived here in the plane of
the tilt (the section through the peg axis and the hole axis), with the theory's assumptions:
rigid bodies, point contacts, Coulomb friction with one coefficient, quasi-static motion
(inertia neglected), and for the force analysis small tilts and d ≈ D. Pure numpy; of the
package only the neutral input checks are imported, so the simulator, notebooks and tests can
all use it.

Symbols (SI: metres, radians, newtons):

- ``d`` peg diameter, ``r = d/2``; ``D`` hole diameter; clearance ``D − d`` (diametral);
- ``theta`` tilt of the peg axis from the hole axis;
- ``c`` axial height of the hole's chamfer: the wall begins at depth ``c`` below the top;
- ``rho`` radius of the rounded edges (peg rim and the hole's wall-chamfer edge; 0 = sharp);
- ``beta`` chamfer angle from the hole axis (enters only with ``rho > 0``);
- ``l`` insertion depth at two-point contact, measured along the peg axis from the peg tip to
  the contact on the hole's mouth edge;
- ``mu`` Coulomb friction coefficient; ``lambda = l / (mu D)``.

Geometry of two-point contact (peg tilted so that its top leans to +x): the peg's trailing
bottom corner touches the wall at ``x = −D/2`` and its leading side touches the mouth edge at
``x = +D/2``, depth ``c``. The horizontal span between the two contacts is ``d cos θ + l sin θ``,
which must equal ``D``:

    l = (D − d cos θ) / sin θ                                            (two-point depth, axial)

and the depth of the tip centre below the plate top is

    z2 = c + l cos θ − r sin θ = (D − d cos θ) / tan θ + c − r sin θ.

With both edges rounded by ``rho`` (the peg rim's round touches the wall, the peg side touches
the round of the wall-chamfer edge, whose centre lies ``rho tan(beta/2)`` below the sharp
edge's depth), the same construction gives

    z2_rho = z2 + rho (cos θ − sin θ + tan(beta / 2)),

about ``1.41 rho`` deeper for a 45° chamfer at small tilts.

Forces (moment ``M`` about the tip centre, positive when it turns the peg's top towards −x,
i.e. M = −M_y; ``F_x`` lateral, ``F_z > 0`` pushing in; both applied *to* the peg by its
support at the tip). In the two-point contact above, sliding in with both contacts at the
friction limit gives the line

    M / (r F_z) = −λ − μ (1 + λ) F_x / F_z,        −1/μ ≤ F_x / F_z ≤ 1/μ,

and the mirror image (peg tilted the other way) ``M/(r F_z) = +λ − μ(1 + λ) F_x/F_z``. A peg in
one-point contact slides when its contact force lies on the friction cone's edge, at
``F_x / F_z = ∓1/μ``. For λ > 1 the applied ratios that let the peg slide in fill the
parallelogram bounded by the two two-point lines and the two one-point lines; outside it, a
static equilibrium with the contact forces inside their friction cones exists: the peg jams.
Its corners are

    (−1/μ, 1), (−1/μ, 1 + 2λ), (1/μ, −1), (1/μ, −1 − 2λ).

Wedging: with zero applied wrench, two-point contact forces along the line joining the
contacts are in equilibrium when that line lies in both friction cones, i.e. when
``l < μ D`` (λ < 1); the peg can then stay stuck with no applied force at all. Deeper
(λ > 1) it cannot wedge.
"""

from __future__ import annotations

import numpy as np

from peginhole.config import ParameterError, finite_array


def _check(name: str, value, lo: float | None = None, hi: float | None = None, *, open_lo: bool = False):
    a = finite_array(value, name)  # the package's one check of numbers (one-line ParameterError)
    if lo is not None and (np.any(a <= lo) if open_lo else np.any(a < lo)):
        raise ParameterError(f"{name} = {value!r} must be {'>' if open_lo else '>='} {lo}")
    if hi is not None and np.any(a > hi):
        raise ParameterError(f"{name} = {value!r} must be <= {hi}")
    return a


def two_point_length(D: float, d: float, theta) -> np.ndarray:
    """Axial insertion depth ``l = (D − d cos θ) / sin θ`` [m] at which a peg tilted by ``theta``
    [rad] touches both walls (tip corner on one wall, side on the opposite mouth edge)."""
    D = float(_check("D", D, 0.0, open_lo=True))
    d = float(_check("d", d, 0.0, open_lo=True))
    if d >= D:
        raise ParameterError(f"d = {d!r} must be smaller than D = {D!r} (positive clearance)")
    th = _check("theta", theta, 0.0, np.pi / 2, open_lo=True)
    return (D - d * np.cos(th)) / np.sin(th)


def two_point_depth(D: float, d: float, theta, c: float = 0.0, rho: float = 0.0,
                    chamfer_angle: float = np.pi / 4) -> np.ndarray:
    """Depth [m] of the peg's tip centre below the hole's top face at two-point contact.

    ``z2 = (D − d cos θ)/tan θ + c − r sin θ`` for sharp edges; with edges rounded by ``rho``
    add ``rho (cos θ − sin θ + tan(β/2))`` (module docstring).
    """
    c = float(_check("c", c, 0.0))
    rho = float(_check("rho", rho, 0.0))
    beta = float(_check("chamfer_angle", chamfer_angle, 0.0, np.pi / 2, open_lo=True))
    th = _check("theta", theta, 0.0, np.pi / 2, open_lo=True)
    l = two_point_length(D, d, th)
    z2 = c + l * np.cos(th) - 0.5 * d * np.sin(th)
    return z2 + rho * (np.cos(th) - np.sin(th) + np.tan(0.5 * beta))


def tilt_for_two_point_length(D: float, d: float, l) -> np.ndarray:
    """The tilt [rad] at which two-point contact happens at axial depth ``l`` [m]: the root of
    ``l sin θ + d cos θ = D`` in (0, π/2), ``θ = asin(D / √(l² + d²)) − atan2(d, l)`` (the
    smaller of the two roots). Two-point contact needs ``l > √(D² − d²)``, the depth at the
    largest tilt that still fits, ``cos θ = d/D``."""
    D = float(_check("D", D, 0.0, open_lo=True))
    d = float(_check("d", d, 0.0, open_lo=True))
    if d >= D:
        raise ParameterError(f"d = {d!r} must be smaller than D = {D!r} (positive clearance)")
    l = _check("l", l, 0.0, open_lo=True)
    h = np.hypot(l, d)
    if np.any(h <= D):
        raise ParameterError(f"l = {l!r} m is below the shallowest two-point depth sqrt(D^2 - d^2) = "
                         f"{np.sqrt(D * D - d * d):.4g} m")
    return np.arcsin(D / h) - np.arctan2(d, l)


def wedging_lambda(l, mu: float, D: float) -> np.ndarray:
    """``λ = l / (μ D)``: below 1 a two-point contact can wedge, above it cannot."""
    mu = float(_check("mu", mu, 0.0, open_lo=True))
    D = float(_check("D", D, 0.0, open_lo=True))
    return _check("l", l, 0.0) / (mu * D)


def can_wedge(l, mu: float, D: float) -> np.ndarray:
    """Whitney's wedging condition: two-point contact at depth ``l`` can wedge iff ``l < μ D``."""
    return wedging_lambda(l, mu, D) < 1.0


def two_point_line(fx_over_fz, mu: float, lam: float, side: int = -1) -> np.ndarray:
    """``M/(r F_z)`` on the two-point sliding line at ``F_x/F_z``:
    ``side·λ − μ(1 + λ) F_x/F_z`` (``side = −1``: the peg's top leans to +x)."""
    if side not in (-1, 1):
        raise ParameterError(f"side = {side!r} must be -1 or 1")
    mu = float(_check("mu", mu, 0.0, open_lo=True))
    lam = float(_check("lam", lam, 0.0))
    return side * lam - mu * (1.0 + lam) * np.asarray(fx_over_fz, dtype=float)


def jamming_parallelogram(mu: float, lam: float) -> np.ndarray:
    """Corners (4, 2) of the slide region in the ``(F_x/F_z, M/(r F_z))`` plane, in order:
    ``(−1/μ, 1), (−1/μ, 1 + 2λ), (1/μ, −1), (1/μ, −1 − 2λ)``."""
    mu = float(_check("mu", mu, 0.0, open_lo=True))
    lam = float(_check("lam", lam, 0.0))
    a = 1.0 / mu
    return np.array([[-a, 1.0], [-a, 1.0 + 2.0 * lam], [a, -1.0], [a, -1.0 - 2.0 * lam]])


def slides(fx_over_fz, m_over_rfz, mu: float, lam: float) -> np.ndarray:
    """True where the applied ratios lie inside the parallelogram (the peg slides in),
    False where it jams (λ ≥ 1; below 1 a two-point contact may wedge whatever is applied)."""
    a = np.asarray(fx_over_fz, dtype=float)
    b = np.asarray(m_over_rfz, dtype=float)
    lo = two_point_line(a, mu, lam, side=-1)
    hi = two_point_line(a, mu, lam, side=1)
    return (np.abs(a) <= 1.0 / mu) & (b >= lo) & (b <= hi)
