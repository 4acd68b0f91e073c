"""A large-deflection (elastica) whisker pushed by a point object, with a sliding contact.

A second whisker law beside the quasi-static small-deflection cantilever of
:mod:`feeler.synth.whisker`, on the same geometry and material (:class:`WhiskerParameters`:
160 mm long, 140 mm outside the follicle, a linear taper, Young's modulus ``E``).

**The rod.** An inextensible, unshearable tapered Euler–Bernoulli rod clamped at the follicle
exit, arc length ``s`` from the follicle (mm), tangent angle ``θ(s)`` with ``θ(0) = 0``,
position ``x'(s) = (cos θ, sin θ)``, bending stiffness ``EI(s) = E π d(s)⁴ / 64`` (N·mm²) and
bending moment ``M(s) = EI(s) θ'(s)`` (N·mm).

**The contact.** During a body whisk the whisker turns by ``φ`` about its base past first
contact with a point object at distance ``r`` from the follicle; in the whisker's base frame the
object sits at ``P = r (cos φ, sin φ)``. The contact is frictionless, so the object pushes the
rod with a force ``F`` along the rod's normal ``n_c = (-sin θ_c, cos θ_c)`` at the contact arc
length ``s_c``, where the rod passes through ``P``; ``s_c`` is not fixed on the rod: it slides
outward as the whisker bends (the bent rod is longer than its chord ``|P| = r``). Beyond the
contact the rod is straight and unloaded. Equilibrium of the piece ``[s, s_c]`` gives
``M(s) = (P - x(s)) × F n_c``, so on ``0 <= s <= s_c``

    θ'(s) = M(s) / EI(s),      M'(s) = -F cos(θ(s) - θ_c),      M(s_c) = 0,

the planar elastica ``(EI θ')' = -F cos(θ - θ_c)``. The sensor reads the base moment
``M_0 = M(0) = F (P · t_c)`` (``t_c`` the tangent at the contact), the quantity the cantilever
law gives as ``r² φ / C(r)`` and to which it reduces for small ``φ`` (tested).

**Solving it.** Written in ``α = θ - θ_c`` the problem has no unknown at the contact end:
given ``(s_c, F)``, integrating ``α' = M/EI, M' = -F cos α`` from ``α(s_c) = M(s_c) = 0``
down to the base (:func:`scipy.integrate.solve_ivp`, one vectorised call for a whole grid)
gives ``θ_c = -α(0)``, the chord ``(C, S) = ∫_0^{s_c} (cos α, sin α) ds`` and so
``|P| = √(C² + S²)``, ``φ = θ_c + atan2(S, C)`` and ``M_0``. This forward map is tabulated once
per whisker geometry on a grid of ``s_c`` and of the load ``q = F C_lin(s_c) / s_c``
(``C_lin`` the linear compliance, so ``q ≈ φ`` for small loads) and smoothed by bicubic
splines; a contact ``(r, φ)`` is found by Newton's method on the splines. Moments scale with
``E`` and forces with ``E``, so the table is made for ``E = 1 GPa`` and cached per
``(length, outside, base and tip diameter)``. :func:`solve_elastica` solves one contact
directly as a boundary value problem (:func:`scipy.integrate.solve_bvp`), to check the table.

**Slipping off the tip.** The contact slides outward with ``φ``; when ``s_c`` reaches the tip
(``s_c = outside_mm``) the object slips off and the contact is lost. For a contact at
distance ``r`` that happens at the sweep ``φ_slip(r)``, which falls to 0 as ``r`` nears the
tip: an object exactly at the tip (``r = outside_mm``) cannot be touched by a bent inextensible
whisker and slips off at once. In a whisk the contact stays lost for the rest of the whisk.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_bvp, solve_ivp
from scipy.interpolate import CubicSpline, RectBivariateSpline

from feeler.errors import ParameterError
from feeler.synth.whisker_presets import WhiskerParameters

__all__ = [
    "ElasticaContact",
    "ElasticaTable",
    "elastica_base_moment_nmm",
    "elastica_contact",
    "elastica_table",
    "elastica_whisk_moment_nmm",
    "solve_elastica",
]

#: Nearest contact to the follicle the table covers, mm.
S_MIN_MM = 1.0
#: Largest load ``q`` (about the sweep angle for small loads, rad) the table covers.
Q_MAX = 1.0
_NS, _NQ = 96, 41


def _ei_per_gpa(w: WhiskerParameters, s_mm):
    """Bending stiffness for ``E = 1 GPa``, N·mm²."""
    return 1e3 * math.pi * w.diameter_mm(s_mm) ** 4 / 64.0


def _linear_compliance_gpa(w: WhiskerParameters, s_c: np.ndarray) -> np.ndarray:
    """``C_lin(s_c) = ∫_0^{s_c} (s_c - s)² / EI(s) ds`` for ``E = 1 GPa``, mm/N."""
    s = s_c[..., None] * np.linspace(0.0, 1.0, 513)
    return np.trapezoid((s_c[..., None] - s) ** 2 / _ei_per_gpa(w, s), s, axis=-1)


def _forward(w: WhiskerParameters, s_c: np.ndarray, f_n: np.ndarray):
    """Chord length, chord angle, base moment and contact slope for contacts ``(s_c, F)``.

    ``E = 1 GPa``; arrays of one shape ``(n,)``. Integrates ``u = s / s_c`` from 1 to 0.
    """
    n = s_c.size

    def rhs(u, y):
        a, m = y[:n], y[n : 2 * n]
        ei = _ei_per_gpa(w, s_c * u)
        ca, sa = np.cos(a), np.sin(a)
        return np.concatenate([s_c * m / ei, -s_c * f_n * ca, -s_c * ca, -s_c * sa])

    sol = solve_ivp(rhs, (1.0, 0.0), np.zeros(4 * n), method="DOP853", rtol=1e-10, atol=1e-12)
    if not sol.success:  # pragma: no cover - smooth, non-stiff problem
        raise RuntimeError(f"elastica integration failed: {sol.message}")
    a0, m0, c, sn = sol.y[:, -1].reshape(4, n)
    theta_c = -a0
    return np.hypot(c, sn), theta_c + np.arctan2(sn, c), m0, theta_c


class ElasticaTable:
    """The tabulated forward map of one whisker geometry (``E = 1 GPa``).

    Attributes
    ----------
    s_mm : ndarray, shape (n_s,)
        Contact arc lengths, mm (``S_MIN_MM`` … ``outside_mm``).
    q : ndarray, shape (n_q,)
        Loads ``F C_lin(s_c) / s_c`` (0 … ``Q_MAX``).
    rho_mm, phi_rad, moment_nmm : ndarray, shape (n_s, n_q)
        Chord ``|P|``, its angle ``φ`` and the base moment per GPa of modulus.
    """

    def __init__(self, w: WhiskerParameters) -> None:
        self.outside_mm = float(w.outside_mm)
        u = np.linspace(0.0, 1.0, _NS)
        self.s_mm = S_MIN_MM + (self.outside_mm - S_MIN_MM) * (1 - (1 - u) ** 1.5)
        self.q = np.linspace(0.0, Q_MAX, _NQ)
        S, Q = np.meshgrid(self.s_mm, self.q, indexing="ij")
        self._log_c = CubicSpline(np.log(self.s_mm),
                                  np.log(_linear_compliance_gpa(w, self.s_mm)))
        force = Q * S / self.c_lin(S)
        rho, phi, m0, _ = _forward(w, S.ravel(), force.ravel())
        self.rho_mm, self.phi_rad, self.moment_nmm = (
            v.reshape(S.shape) for v in (rho, phi, m0))
        # the ratio of the base moment to linear theory, 1 at zero load: smooth and well scaled
        lin = Q * S * S / self.c_lin(S)
        ratio = np.where(Q > 0, self.moment_nmm / np.where(Q > 0, lin, 1.0), 1.0)
        self._rho = RectBivariateSpline(self.s_mm, self.q, self.rho_mm)
        self._phi = RectBivariateSpline(self.s_mm, self.q, self.phi_rad)
        self._ratio = RectBivariateSpline(self.s_mm, self.q, ratio)
        # slip-off: the chord and its angle of contacts at the tip, against the load
        qf = np.linspace(0.0, Q_MAX, 4001)
        tip = np.full_like(qf, self.outside_mm)
        self._tip_rho = self._rho.ev(tip, qf)[::-1]  # increasing
        self._tip_phi = self._phi.ev(tip, qf)[::-1]

    def c_lin(self, s_mm) -> np.ndarray:
        """Linear compliance ``C_lin(s)`` for ``E = 1 GPa``, mm/N."""
        return np.exp(self._log_c(np.log(s_mm)))

    def slip_phi_rad(self, r_mm: np.ndarray) -> np.ndarray:
        """The sweep at which a contact at ``r_mm`` reaches the tip and slips off, rad."""
        r = np.asarray(r_mm, dtype=float)
        out = np.interp(r, self._tip_rho, self._tip_phi, left=np.inf, right=0.0)
        return np.where(r >= self.outside_mm, 0.0, out)

    def solve(self, r_mm: np.ndarray, phi_rad: np.ndarray):
        """Contact arc length (mm), load ``q`` and base moment per GPa for contacts inside."""
        r = np.asarray(r_mm, dtype=float)
        phi = np.asarray(phi_rad, dtype=float)
        s, q = r.copy(), phi.copy()
        for _ in range(30):
            e1 = self._rho.ev(s, q) - r
            e2 = self._phi.ev(s, q) - phi
            a, b = self._rho.ev(s, q, dx=1), self._rho.ev(s, q, dy=1)
            c, d = self._phi.ev(s, q, dx=1), self._phi.ev(s, q, dy=1)
            det = a * d - b * c
            ds = (d * e1 - b * e2) / det
            dq = (a * e2 - c * e1) / det
            s = np.clip(s - ds, S_MIN_MM, self.outside_mm)
            q = np.clip(q - dq, 0.0, Q_MAX)
            if max(np.max(np.abs(ds), initial=0.0), np.max(np.abs(dq), initial=0.0)) < 1e-11:
                break
        lin = q * s * s / self.c_lin(s)
        return s, q, self._ratio.ev(s, q) * lin


def _geometry(w: WhiskerParameters) -> tuple[float, float, float, float]:
    return (float(w.length_mm), float(w.outside_mm), float(w.base_diameter_mm),
            float(w.tip_diameter_mm))


@functools.lru_cache(maxsize=64)
def _table_for(geometry: tuple[float, float, float, float]) -> ElasticaTable:
    length, outside, d0, d1 = geometry
    return ElasticaTable(WhiskerParameters(length_mm=length, outside_mm=outside,
                                           base_diameter_mm=d0, tip_diameter_mm=d1))


def elastica_table(whisker: WhiskerParameters | None = None) -> ElasticaTable:
    """The (cached) elastica table of a whisker's geometry; its modulus does not matter."""
    return _table_for(_geometry(whisker or WhiskerParameters()))


@dataclass(frozen=True)
class ElasticaContact:
    """Quasi-static contacts of an elastica whisker; arrays of the broadcast input shape.

    Attributes
    ----------
    moment_nmm : ndarray
        Base moment, N·mm (0 where the contact slipped off or ``φ <= 0``).
    contact_s_mm : ndarray
        Arc length of the contact from the follicle, mm (``>= r``; NaN where slipped).
    force_n : ndarray
        Contact force, normal to the whisker, N (0 where slipped).
    slipped : ndarray of bool
        The contact reached the tip and slipped off (``φ > φ_slip(r)``).
    """

    moment_nmm: np.ndarray
    contact_s_mm: np.ndarray
    force_n: np.ndarray
    slipped: np.ndarray


def _check_r(r: np.ndarray, w: WhiskerParameters, name: str = "r_mm") -> None:
    if np.any(~np.isfinite(r)) or np.any(r < S_MIN_MM) or np.any(r > w.outside_mm):
        raise ParameterError(
            f"{name} must be in [{S_MIN_MM:g}, {w.outside_mm:g}] mm (the whisker outside the "
            f"follicle), got {r.min() if r.size else r!r}..{r.max() if r.size else r!r}"
        )


def elastica_contact(r_mm, phi_rad, whisker: WhiskerParameters | None = None) -> ElasticaContact:
    """Base moment, contact position and force of a whisker swept ``φ`` past contact at ``r``.

    Parameters
    ----------
    r_mm : float or array-like
        Distance of the point object from the follicle, ``1 <= r <= outside_mm``, mm.
    phi_rad : float or array-like
        Sweep past first contact, rad (``<= 0``: no contact).
    whisker : WhiskerParameters, optional

    Returns
    -------
    ElasticaContact
    """
    w = whisker or WhiskerParameters()
    r, phi = np.broadcast_arrays(np.asarray(r_mm, dtype=float), np.asarray(phi_rad, dtype=float))
    _check_r(r, w)
    if np.any(~np.isfinite(phi)):
        raise ParameterError("phi_rad must be finite numbers, found NaN or infinity")
    tab = elastica_table(w)
    shape = r.shape
    r, phi = r.ravel(), phi.ravel()
    slipped = (phi > 0) & (phi > tab.slip_phi_rad(r))
    live = (phi > 0) & ~slipped
    moment, s_c, force = np.zeros(r.size), r.copy(), np.zeros(r.size)
    if live.any():
        s, q, m = tab.solve(r[live], phi[live])
        if np.any(q >= Q_MAX):
            raise ParameterError(
                f"phi_rad reaches {phi[live].max():g} rad, beyond the elastica table "
                f"(loads up to q = {Q_MAX:g}); sweep less"
            )
        e = w.youngs_modulus_gpa
        moment[live] = e * m
        s_c[live] = s
        force[live] = e * q * s / tab.c_lin(s)
    s_c[slipped] = np.nan
    return ElasticaContact(moment.reshape(shape), s_c.reshape(shape), force.reshape(shape),
                           slipped.reshape(shape))


def elastica_base_moment_nmm(r_mm, phi_rad, whisker: WhiskerParameters | None = None):
    """Base moment of the elastica whisker, N·mm (0 once slipped off): see the module notes."""
    return elastica_contact(r_mm, phi_rad, whisker).moment_nmm


def elastica_whisk_moment_nmm(r_mm: float, phi_rad: np.ndarray,
                              whisker: WhiskerParameters | None = None) -> np.ndarray:
    """The base moment along one whisk ``φ(t)`` (shape ``(n,)``), N·mm.

    Once the contact slips off the tip it stays lost for the rest of the whisk.
    """
    phi = np.asarray(phi_rad, dtype=float)
    c = elastica_contact(float(r_mm), phi, whisker)
    m = c.moment_nmm.copy()
    lost = np.flatnonzero(c.slipped)
    if lost.size:
        m[lost[0]:] = 0.0
    return m


def solve_elastica(r_mm: float, phi_rad: float, whisker: WhiskerParameters | None = None,
                   *, n_nodes: int = 101, tol: float = 1e-8) -> dict:
    """One contact solved directly as a boundary value problem (:func:`scipy.integrate.solve_bvp`).

    States ``(θ, M, x, y)`` on ``u = s / s_c ∈ [0, 1]``, unknown parameters ``(F, θ_c, s_c)``;
    conditions ``θ(0) = x(0) = y(0) = 0``, ``M(1) = 0``, ``θ(1) = θ_c``, ``x(1), y(1) = P``.
    The initial guess is the linear beam. Independent of the table: it checks it.

    Returns
    -------
    dict
        ``moment_nmm``, ``force_n``, ``contact_s_mm``, ``theta_c_rad``, ``s_mm`` (n,),
        ``x_mm`` (n,), ``y_mm`` (n,) the shape up to the contact.

    Raises
    ------
    ParameterError
        If the solver does not converge (e.g. the contact would lie beyond the tip).
    """
    w = whisker or WhiskerParameters()
    r, phi = float(r_mm), float(phi_rad)
    _check_r(np.asarray([r]), w)
    e = w.youngs_modulus_gpa
    px, py = r * math.cos(phi), r * math.sin(phi)

    def fun(u, y, p):
        f_n, th_c, s_c = p
        ei = e * _ei_per_gpa(w, s_c * u)
        th, m = y[0], y[1]
        return np.vstack([s_c * m / ei, -s_c * f_n * np.cos(th - th_c),
                          s_c * np.cos(th), s_c * np.sin(th)])

    def bc(ya, yb, p):
        return np.array([ya[0], ya[2], ya[3], yb[1], yb[0] - p[1], yb[2] - px, yb[3] - py])

    c_lin = float(_linear_compliance_gpa(w, np.asarray(r))) / e
    f0 = r * phi / c_lin
    u = np.linspace(0.0, 1.0, int(n_nodes))
    s = r * u
    ei = e * _ei_per_gpa(w, s)
    m = f0 * (r - s)
    th = np.concatenate([[0.0], np.cumsum(0.5 * (m[1:] / ei[1:] + m[:-1] / ei[:-1])
                                          * np.diff(s))])
    y_lin = np.concatenate([[0.0], np.cumsum(0.5 * (th[1:] + th[:-1]) * np.diff(s))])
    guess = np.vstack([th, m, s, y_lin])
    sol = solve_bvp(fun, bc, u, guess, p=[f0, th[-1], r], tol=tol, max_nodes=20000)
    if not sol.success or sol.p[2] > w.outside_mm:
        raise ParameterError(
            f"no elastica contact at r_mm={r:g}, phi_rad={phi:g}: "
            + (sol.message if not sol.success else "the contact would lie beyond the tip")
        )
    f_n, th_c, s_c = (float(v) for v in sol.p)
    uu = np.linspace(0.0, 1.0, 201)
    yy = sol.sol(uu)
    return {"moment_nmm": float(sol.sol(0.0)[1]), "force_n": f_n, "contact_s_mm": s_c,
            "theta_c_rad": th_c, "s_mm": s_c * uu, "x_mm": yy[2], "y_mm": yy[3]}
