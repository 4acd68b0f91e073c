"""The rod-tip accelerometer: contact dynamics, resonance and an 8-bit ADC.

Model (after Giguère & Dudek, "Surface identification using simple contact dynamics for mobile
robots", ICRA 2009): an aluminium rod is dragged at about 40° to the ground; a single-axis
accelerometer at its tip reads the vertical (sagittal) acceleration, sampled at 4 kHz, 8 bit.

1. **Drag.** The speed is ``v(t) = v_run exp(σ_v u(t) - σ_v²/2)`` with ``u`` a unit-variance
   first-order (Ornstein–Uhlenbeck) process of correlation time ``speed_corr_s``; the distance
   travelled ``x(t) = ∫ v dt`` maps the surface profile ``h(x)`` onto time.
2. **Tip geometry.** The tip is a ball of radius ``r``; it rides on the morphological dilation
   of the profile (:func:`feeler.synth.profiles.tip_envelope`).
3. **Ground compliance.** Soft ground low-passes the contact height (second-order Butterworth
   at ``compliance_hz``).
4. **Contact and flight.** The rod presses the tip down with at most ``preload_mps2``. Where the
   ground falls away faster than that, the tip flies ballistically and lands with an impact
   (restitution ``e``): :func:`ballistic_contact`.
5. **Contact bandwidth.** The tip acceleration ``ÿ`` is low-passed at ``contact_hz`` (a soft
   contact spreads a shock).
6. **Rod resonance.** The accelerometer sees the tip through a damped second-order resonance
   (base-excitation transmissibility) ``H(s) = (2ζω₀ s + ω₀²) / (s² + 2ζω₀ s + ω₀²)``
   whose frequency drifts slowly within a run (grip and angle of a hand-held rod change).
7. **Sensor.** Anti-alias low-pass, decimation to ``rate_hz``, white noise, a per-run offset,
   scaling by the full scale, clipping and quantisation to ``bits`` bits: values are full-scale
   fractions ``k / 2^(bits-1)`` in ``[-1, 1)``, as a sound-card ADC.

Everything before the decimation runs at ``oversample × rate_hz`` so that impacts do not
alias. Step 4 is sequential by nature and is a tight per-sample loop (about 0.2 µs per sample);
the rest is vectorised (``scipy.signal`` filters, FFTs, a morphological dilation). Ten
surfaces × 60 s take about 5 s on one core.

The paper gives no rod or surface parameters: the values here are plausible magnitudes, tuned
so that the paper's features and network give results like its Table I (see
:mod:`feeler.synth.presets`).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import asdict, dataclass, replace
from types import MappingProxyType
from typing import Any

import numpy as np
from scipy import signal

from feeler._validation import check_choice, check_int, check_real, check_rng
from feeler.errors import ParameterError
from feeler.synth.presets import ROD_MODELS, SurfacePreset, effective_preset, get_preset
from feeler.synth.profiles import surface_profile, tip_envelope
from feeler.synth.sensor import drifting_resonance, lowpass, quantize

__all__ = [
    "HAND_ROD",
    "RIGS",
    "ROBOT_ROD",
    "RodParameters",
    "as_generator",
    "ballistic_contact",
    "drag_speed",
    "lognormal_process",
    "rig_rod",
    "rod_signal",
    "simulate_rod",
]

_G = 9.81  # m/s²


@dataclass(frozen=True)
class RodParameters:
    """The rod, its accelerometer and the way it is dragged (shared by all surfaces).

    Parameters
    ----------
    tip_radius_m : float
        Radius of the rounded tip, m.
    preload_mps2 : float
        Largest downward acceleration the rod can give its tip (gravity and elastic preload over
        the effective tip mass), m/s².
    resonance_hz, damping_ratio : float
        The rod's tip resonance ``f₀`` and damping ratio ``ζ``.
    resonance_variation : float
        Relative RMS drift of ``f₀`` within a run (the grip and the angle of a hand-held rod
        change), with the correlation time ``speed_corr_s``; multiplied by ``difficulty``.
    sensor_bandwidth_hz : float
        Anti-alias (accelerometer) bandwidth, Hz; capped at 0.45 × the output rate.
    noise_rms_mps2 : float
        White accelerometer noise, m/s² RMS.
    full_scale_mps2 : float
        Acceleration that maps to full scale (1.0), m/s².
    speed_variation : float
        Relative RMS of the slow random speed variation within a run; multiplied by
        ``difficulty``.
    speed_corr_s : float
        Correlation time of that variation, s.
    max_climb_mps : float
        Largest upward velocity the ground can give the tip (see :func:`ballistic_contact`), m/s.
    offset_rms_mps2 : float
        RMS of a run's constant offset (gravity projection, ADC bias) at difficulty 1, m/s².
    run_speed_sigma : float
        Log-normal spread of a run's mean speed about the nominal one at difficulty 1.
    oversample : int
        Simulation rate as a multiple of the output rate.
    spacing_m : float
        Sample spacing of the surface profile, m.
    lead_in_s : float
        Simulated and discarded before the first sample, so filters have settled, s.
    """

    tip_radius_m: float = 3e-3
    preload_mps2: float = 3.0 * _G
    resonance_hz: float = 450.0
    resonance_variation: float = 0.08
    damping_ratio: float = 0.05
    sensor_bandwidth_hz: float = 1500.0
    noise_rms_mps2: float = 0.3
    full_scale_mps2: float = 250.0
    speed_variation: float = 0.12
    speed_corr_s: float = 0.3
    max_climb_mps: float = 0.15
    offset_rms_mps2: float = 0.3
    run_speed_sigma: float = 0.03
    oversample: int = 2
    spacing_m: float = 1e-4
    lead_in_s: float = 0.05

    def __post_init__(self) -> None:
        for key in (
            "tip_radius_m", "preload_mps2", "resonance_hz", "sensor_bandwidth_hz",
            "full_scale_mps2", "speed_corr_s", "spacing_m", "max_climb_mps",
        ):
            check_real(key, getattr(self, key), low=0, low_open=True)
        for key in (
            "noise_rms_mps2", "speed_variation", "offset_rms_mps2", "lead_in_s",
            "resonance_variation", "run_speed_sigma",
        ):
            check_real(key, getattr(self, key), low=0)
        check_real("damping_ratio", self.damping_ratio, low=0, high=1, low_open=True,
                   high_open=True)
        check_int("oversample", self.oversample, low=1)

    def to_dict(self) -> dict[str, Any]:
        """The parameters as a plain dict."""
        return asdict(self)


#: The smaller rod of the paper's robot experiments (Table II): mounted on the robot, so its
#: resonance is higher and barely drifts, the robot holds its speed (2 % instead of a hand's
#: 12 %, 1 % between runs), and the sound card's input gain is set for the weaker signal at
#: 0.15 m/s (full scale 60 m/s² instead of 250).
ROBOT_ROD = RodParameters(
    resonance_hz=700.0, resonance_variation=0.02, speed_variation=0.02, full_scale_mps2=60.0,
    run_speed_sigma=0.01,
)

#: The hand-dragged rod of the ``physical`` model (Table I's data): a hand's pace wanders by
#: 20 % within a run (correlation 0.4 s) and 2 % between sessions; a 4 s window averages
#: several of these swings, a 1 s window hardly any. The hand also clamps the rod: its free
#: length (grip position) and its angle to the ground change as the arm swings, and a
#: cantilever's resonance goes as the inverse square of its free length, so a grip that slides
#: by about ±12 % moves ``f₀`` by about 25 % RMS within a run (same correlation time), where a
#: rod clamped on the robot drifts by 2 %.
HAND_ROD = RodParameters(
    speed_corr_s=0.4, speed_variation=0.2, run_speed_sigma=0.02, resonance_variation=0.25,
)

#: How the rod is carried, per rod model: ``hand`` — dragged by hand at about 0.7 m/s
#: (Table I's data); ``robot`` — :data:`ROBOT_ROD` on a robot at constant speed (Table II).
RIGS = MappingProxyType({
    "calibrated": MappingProxyType({"hand": RodParameters(), "robot": ROBOT_ROD}),
    "physical": MappingProxyType({"hand": HAND_ROD, "robot": ROBOT_ROD}),
})


def rig_rod(rig: str = "hand", rod_model: str = "physical") -> RodParameters:
    """The rod of a rig (``hand`` or ``robot``) under a rod model (:data:`RIGS`)."""
    check_choice("rod_model", rod_model, ROD_MODELS)
    return RIGS[rod_model][check_choice("rig", rig, tuple(RIGS[rod_model]))]


def as_generator(rng: np.random.Generator | int | np.random.SeedSequence) -> np.random.Generator:
    """``rng`` itself, or a new Generator seeded by an int or a SeedSequence."""
    return check_rng("rng", rng)


def lognormal_process(
    n: int, *, rate_hz: float, sigma: float, corr_s: float, rng: np.random.Generator
) -> np.ndarray:
    """A slowly varying positive factor with mean 1, shape ``(n,)``.

    ``exp(sigma u - sigma² / 2)`` where ``u`` is a stationary AR(1) (discretised
    Ornstein–Uhlenbeck) process ``u_t = a u_{t-1} + sqrt(1 - a²) w_t``,
    ``a = exp(-1 / (corr_s rate_hz))``, started in its stationary distribution.
    """
    a = math.exp(-1.0 / (corr_s * rate_hz))
    w = rng.standard_normal(n + 1)
    u, _ = signal.lfilter([math.sqrt(1.0 - a * a)], [1.0, -a], w[1:], zi=[a * w[0]])
    return np.exp(sigma * u - 0.5 * sigma**2)


def drag_speed(
    n: int,
    *,
    rate_hz: float,
    speed_mps: float,
    variation: float,
    corr_s: float,
    rng: np.random.Generator,
) -> np.ndarray:
    """Drag speed with slow random variation, m/s, shape ``(n,)``.

    ``v = speed_mps * m(t)`` with ``m`` a :func:`lognormal_process` of spread ``variation`` and
    correlation time ``corr_s``, so the mean speed is ``speed_mps``.
    """
    return speed_mps * lognormal_process(
        n, rate_hz=rate_hz, sigma=variation, corr_s=corr_s, rng=rng
    )


def ballistic_contact(
    h_m: np.ndarray,
    *,
    dt_s: float,
    preload_mps2: float,
    restitution: float = 0.0,
    max_climb_mps: float | None = None,
) -> np.ndarray:
    """Tip height over a moving ground that it may leave and land on again.

    Discrete contact/flight dynamics with step ``dt``: the free tip follows
    ``y_t = 2 y_{t-1} - y_{t-2} - a dt²`` (constant downward acceleration ``a = preload``). If the
    ground ``h_t`` is at or above that, the ground carries the tip (``y_t = h_t``); otherwise the
    tip is in flight. On landing the tip rebounds with ``e`` times its velocity relative to the
    ground. Thus ``y = h`` where the tip can follow, and flights over every drop steeper than the
    preload allows: a crack, the back of a stone, a rough peak. The ground can give the tip an
    upward velocity of at most ``max_climb_mps``: on a steep edge the rod bends and the tip slows
    down instead of being thrown up at the full geometric rate ``speed × slope``.

    This is a per-sample loop (it is sequential by nature) kept tight on Python floats:
    about 0.2 µs per sample.

    Parameters
    ----------
    h_m : ndarray, shape (n,)
        Ground height under the tip, m, at time steps ``dt_s``.
    dt_s : float
        Time step, s.
    preload_mps2 : float
        Largest downward acceleration of the tip, m/s².
    restitution : float
        Coefficient of restitution ``e`` in [0, 1).
    max_climb_mps : float, optional
        Largest upward tip velocity the ground can impart, m/s; default unlimited.

    Returns
    -------
    ndarray, shape (n,)
        Tip height, m; ``>= h_m`` everywhere.

    Examples
    --------
    A 1 mm step down at 1 kHz with a 1 g preload: the tip falls ``g t²/2`` and is in flight for
    13 samples (``sqrt(2 mm / g) = 14.3 ms``).

    >>> h = np.r_[np.zeros(10), -1e-3 * np.ones(30)]
    >>> y = ballistic_contact(h, dt_s=1e-3, preload_mps2=9.81)
    >>> int((y > h).sum())
    13
    """
    h = np.asarray(h_m, dtype=float)
    n = h.shape[0]
    if n < 3:
        return h.copy()
    c = preload_mps2 * dt_s * dt_s
    e = float(restitution)
    vcap = np.inf if max_climb_mps is None else float(max_climb_mps) * dt_s
    hl = h.tolist()
    out = [0.0] * n
    out[0], out[1] = hl[0], hl[1]
    y2, y1, gprev = hl[0], hl[1], hl[1]
    flying = False
    for i in range(2, n):
        g = hl[i]
        free = 2.0 * y1 - y2 - c
        if g >= free:  # the ground carries the tip
            v = g - gprev  # per step
            if flying:  # impact: rebound relative to the ground
                v += e * (v - (free - y1))
            y2 = g - (v if v < vcap else vcap)
            y1 = g
            flying = False
        else:
            y2 = y1
            y1 = free
            flying = True
        out[i] = y1
        gprev = g
    return np.asarray(out)


def _ground(preset: SurfacePreset, length_m: float, *, rod: RodParameters,
            rng: np.random.Generator) -> tuple[np.ndarray, float]:
    """Step 2's ground under the tip for ``length_m`` of path: heights on a ``rod.spacing_m``
    grid whose sample 0 lies ``margin`` (returned) before the path's start, m."""
    margin = 4.0 * rod.tip_radius_m
    h = surface_profile(preset, float(length_m) + 2 * margin, spacing_m=rod.spacing_m, rng=rng)
    return tip_envelope(h, spacing_m=rod.spacing_m, tip_radius_m=rod.tip_radius_m), margin


def _contact_acceleration(preset: SurfacePreset, ht: np.ndarray, *, fs: float,
                          rod: RodParameters) -> np.ndarray:
    """Steps 3–5 for a stretch of ground heights met at ``fs``: tip acceleration, m/s²."""
    ht = lowpass(ht, preset.compliance_hz, fs)
    y = ballistic_contact(
        ht, dt_s=1.0 / fs, preload_mps2=rod.preload_mps2, restitution=preset.restitution,
        max_climb_mps=rod.max_climb_mps,
    )
    acc = np.zeros_like(y)
    acc[1:-1] = (y[2:] - 2.0 * y[1:-1] + y[:-2]) * (fs * fs)
    return lowpass(acc, preset.contact_hz, fs)


def stretch_bounds(labels: np.ndarray) -> np.ndarray:
    """Bounds of the stretches of equal consecutive ``labels``: ``[0, ..., len(labels)]``.

    >>> stretch_bounds(np.array([0, 0, 1, 1, 1, 0])).tolist()
    [0, 2, 5, 6]
    """
    return np.concatenate(([0], np.flatnonzero(np.diff(labels)) + 1, [len(labels)]))


def _retrace_acceleration(
    presets: list[SurfacePreset], grounds: list[tuple[np.ndarray, float]], starts_m: np.ndarray,
    back_m: np.ndarray, *, fs: float, rod: RodParameters,
) -> tuple[np.ndarray, np.ndarray]:
    """The drive back over the outbound ground: tip acceleration and the outbound segment
    under the tip at each sample.

    ``back_m`` is the distance driven back (from 0 at the turn); the tip is at outbound position
    ``starts_m[-1] - back_m`` and meets each segment's ground (``grounds``, from
    :func:`_ground`) in reverse. Steps 3–5 run piecewise, one piece per segment crossed.
    """
    pos = starts_m[-1] - back_m
    seg = np.clip(np.searchsorted(starts_m, pos, side="right") - 1, 0, len(presets) - 1)
    acc = np.empty_like(pos)
    for a, b in itertools.pairwise(stretch_bounds(seg)):
        i = int(seg[a])
        h, margin = grounds[i]
        local = pos[a:b] - starts_m[i] + margin
        ht = np.interp(local, np.arange(h.shape[0]) * rod.spacing_m, h)
        acc[a:b] = _contact_acceleration(presets[i], ht, fs=fs, rod=rod)
    return acc, seg


# Log-normal spread of the rod parameters between runs at difficulty 1.
_ROD_SIGMA = MappingProxyType({"preload_mps2": 0.05, "resonance_hz": 0.02,
                               "damping_ratio": 0.05, "full_scale_mps2": 0.02})


def simulate_rod(
    segments: list[tuple[str | SurfacePreset, int]],
    *,
    rate_hz: float,
    speed_mps: float,
    rng: np.random.Generator,
    difficulty: float,
    bits: int | None,
    rod: RodParameters,
    rod_model: str = "physical",
    back: int = 0,
) -> tuple[np.ndarray, dict[str, Any]]:
    """One continuous drive over consecutive surfaces (the engine behind :func:`rod_signal`).

    Streams spawned from ``rng``, in order: the run's rod parameters, the speed, the sensor
    noise, the surfaces (split into one child per distinct surface for its run parameters, so a
    surface met twice keeps them, and one child per segment for its profile) and the resonance
    drift. The rod's run-to-run spread (``_ROD_SIGMA``, mean speed ``run_speed_sigma``,
    offset) and its within-run variation (``speed_variation``, ``resonance_variation``) are
    multiplied by ``difficulty``.

    Parameters
    ----------
    segments : list of (surface, n_samples)
        Surfaces in driving order and how many output samples each lasts.
    rate_hz, speed_mps, rng, difficulty, bits, rod, rod_model
        As for :func:`rod_signal` (``rng`` must be a Generator, ``rod`` given).
    back : int
        Output samples driven back after the segments: the robot turns on the spot (taking no
        time) and the tip retraces the outbound ground in reverse -- the same heights, met in
        the other direction, with the rod's own speed, resonance and noise going on. Past the
        outbound start it runs onto more of the first surface (drawn with the first segment's
        ground, which then starts that much earlier). The path is taken to be the same line
        (no lateral offset). With ``back=0`` (the default) nothing changes.

    Returns
    -------
    x : ndarray, shape (sum of n_samples + back,)
        Full-scale fractions in [-1, 1).
    info : dict
        The parameters the run used: ``rod``, ``speed_mps``, ``offset_mps2``, ``presets``;
        with ``back``, also ``back_segments``: the index of the segment under the tip at each
        sample of the drive back, shape ``(back,)``.
    """
    if not isinstance(rod, RodParameters):
        raise ParameterError(f"rod must be a RodParameters, got {type(rod).__name__}")
    check_choice("rod_model", rod_model, ROD_MODELS)
    if bits is not None:
        check_int("bits", bits, low=2, high=24)
    r_rod, r_speed, r_noise, r_surf, r_reso = rng.spawn(5)
    scale = float(difficulty)
    z = r_rod.standard_normal(len(_ROD_SIGMA) + 2)
    rod_run = replace(
        rod,
        speed_variation=rod.speed_variation * scale,
        resonance_variation=rod.resonance_variation * scale,
        **{k: getattr(rod, k) * math.exp(scale * s * zi)
           for (k, s), zi in zip(sorted(_ROD_SIGMA.items()), z[:-2], strict=True)},
    )
    speed_run = speed_mps * math.exp(scale * rod.run_speed_sigma * z[-2])
    offset = scale * rod.offset_rms_mps2 * z[-1]
    os_ = int(rod.oversample)
    fs = rate_hz * os_
    n_lead = int(round(rod.lead_in_s * rate_hz))
    counts = [int(c) for _, c in segments]
    counts[0] += n_lead
    back = check_int("back", back, low=0)
    n_out = sum(counts) * os_
    v = drag_speed(
        n_out + back * os_, rate_hz=fs, speed_mps=speed_run, variation=rod_run.speed_variation,
        corr_s=rod.speed_corr_s, rng=r_speed,
    )
    dist = np.concatenate(([0.0], np.cumsum(v[:-1]))) / fs
    # ground the drive back needs before the outbound start (first segment's ground extends)
    pre = max(0.0, float(dist[-1] - 2.0 * dist[n_out])) if back else 0.0
    presets = [get_preset(surface, rod_model) for surface, _ in segments]
    names = list(dict.fromkeys(p.name for p in presets))
    r_par, r_prof = r_surf.spawn(2)
    run_params = dict(zip(names, r_par.spawn(len(names)), strict=True))
    effective: dict[str, SurfacePreset] = {}  # a surface met twice keeps its parameters
    pieces, used, grounds, starts_m = [], [], [], []
    start = 0
    for i, (preset, count, r_seg) in enumerate(
            zip(presets, counts, r_prof.spawn(len(segments)), strict=True)):
        if preset.name not in effective:
            effective[preset.name] = effective_preset(
                preset, difficulty=scale, rng=run_params[preset.name], model=rod_model
            )
        eff = effective[preset.name]
        used.append(eff)
        stop = start + count * os_
        x = dist[start:stop] - dist[start]
        lead = pre if i == 0 else 0.0
        h, margin = _ground(eff, float(x[-1]) + lead, rod=rod_run, rng=r_seg)
        ht = np.interp(x + margin + lead, np.arange(h.shape[0]) * rod_run.spacing_m, h)
        pieces.append(_contact_acceleration(eff, ht, fs=fs, rod=rod_run))
        grounds.append((h, margin + lead))
        starts_m.append(float(dist[start]))
        start = stop
    back_seg = None
    if back:
        starts_m.append(float(dist[n_out]))
        acc_back, back_seg = _retrace_acceleration(
            used, grounds, np.asarray(starts_m), dist[n_out:] - dist[n_out], fs=fs, rod=rod_run)
        pieces.append(acc_back)
    acc = np.concatenate(pieces)
    f0 = rod_run.resonance_hz * lognormal_process(
        acc.shape[0], rate_hz=fs, sigma=rod_run.resonance_variation, corr_s=rod.speed_corr_s,
        rng=r_reso,
    )
    acc = drifting_resonance(acc, f0, rod_run.damping_ratio, fs, rod_run.resonance_variation)
    acc = lowpass(acc, min(rod_run.sensor_bandwidth_hz, 0.45 * rate_hz), fs, order=4)
    acc = acc[::os_][n_lead:]
    acc = acc + rod_run.noise_rms_mps2 * r_noise.standard_normal(acc.shape[0]) + offset
    x = quantize(acc / rod_run.full_scale_mps2, bits)
    info = {
        "rod": rod_run.to_dict(),
        "speed_mps": speed_run,
        "offset_mps2": offset,
        "presets": [p.to_dict() for p in used],
    }
    if back_seg is not None:
        info["back_segments"] = back_seg[::os_]
    return x, info


def rod_signal(
    preset: str | SurfacePreset,
    duration_s: float,
    *,
    rate_hz: float = 4000.0,
    speed_mps: float = 0.7,
    rng: np.random.Generator | int,
    difficulty: float = 1.0,
    bits: int | None = 8,
    rod: RodParameters | None = None,
    rod_model: str = "physical",
) -> np.ndarray:
    """Synthesise the rod-tip accelerometer signal of one run over one surface.

    See the module docstring for the physics. The generator is spawned into independent
    streams for the run's parameters, the speed, the surface and the sensor noise, so the same
    ``rng`` state always gives the same samples.

    Parameters
    ----------
    preset : str or SurfacePreset
        A surface of :data:`ROD_PRESETS` or its parameters.
    duration_s : float
        Length, s (> 0).
    rate_hz : float
        Output rate, Hz (the paper: 4000).
    speed_mps : float
        Mean drag speed, m/s (the paper: about 0.7).
    rng : numpy.random.Generator or int
        Randomness (an int seeds a new Generator).
    difficulty : float
        >= 0; see :func:`feeler.synth.presets.effective_preset`. It also spreads the run's
        rod parameters, mean speed and offset.
    bits : int or None
        ADC resolution (the paper: 8); None keeps floats (still clipped to [-1, 1)).
    rod : RodParameters, optional
        The rod; default the hand-dragged rod of ``rod_model`` (:func:`rig_rod`).
    rod_model : {"calibrated", "physical"}
        Which surface presets (:data:`feeler.synth.presets.ROD_MODELS`): ``calibrated``, tuned
        towards the paper's confusions, or ``physical`` (:mod:`feeler.synth.physical`).

    Returns
    -------
    ndarray, shape (round(duration_s * rate_hz),)
        Full-scale fractions in ``[-1, 1)``; with ``bits=8`` multiples of 1/128.

    Examples
    --------
    >>> x = rod_signal("paving", 0.5, rng=0)
    >>> x.shape, bool(x.min() >= -1 and x.max() < 1), len(np.unique(x)) <= 256
    ((2000,), True, True)
    """
    duration_s = check_real("duration_s", duration_s, low=0, low_open=True)
    rate_hz = check_real("rate_hz", rate_hz, low=0, low_open=True)
    speed_mps = check_real("speed_mps", speed_mps, low=0, low_open=True)
    check_real("difficulty", difficulty, low=0)
    n = int(round(duration_s * rate_hz))
    if n < 1:
        raise ParameterError(f"duration_s={duration_s} is shorter than one sample at {rate_hz} Hz")
    x, _ = simulate_rod(
        [(get_preset(preset, rod_model), n)], rate_hz=rate_hz, speed_mps=speed_mps,
        rng=as_generator(rng), difficulty=difficulty, bits=bits, rod=rod or rig_rod("hand", rod_model),
        rod_model=rod_model,
    )
    return x


