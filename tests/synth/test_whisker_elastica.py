"""The elastica whisker law: linear limit, monotonicity, sliding and slipping, the default law."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from feeler.errors import ParameterError
from feeler.synth import (
    WhiskerParameters,
    elastica_contact,
    solve_elastica,
    synth_contact_set,
    whisker_contact,
)
from feeler.synth.whisker import base_moment_nmm
from feeler.synth.whisker_elastica import elastica_whisk_moment_nmm

UNIFORM = WhiskerParameters(base_diameter_mm=1.0, tip_diameter_mm=1.0)


def test_small_deflection_matches_the_uniform_cantilever():
    # a point load F at r on a uniform clamped beam: deflection F r³ / 3EI, base moment F r
    ei = UNIFORM.youngs_modulus_gpa * 1e3 * math.pi / 64  # N mm², d = 1 mm
    for r in (40.0, 100.0, 130.0):
        phi = 1e-3
        c = elastica_contact(r, phi, UNIFORM)
        f_lin = 3 * ei * (r * phi) / r**3
        assert float(c.force_n) == pytest.approx(f_lin, rel=1e-5)
        assert float(c.moment_nmm) == pytest.approx(3 * ei * phi / r, rel=1e-5)


def test_small_deflection_matches_the_tapered_cantilever():
    w = WhiskerParameters()

    def compliance(r):  # ∫_0^r (r - s)² / EI(s) ds, the analytic tip-load compliance
        def f(s):
            return (r - s) ** 2 / (w.youngs_modulus_gpa * 1e3 * math.pi
                                   * float(w.diameter_mm(s)) ** 4 / 64)
        return quad(f, 0.0, r, epsabs=0, epsrel=1e-10)[0]

    for r in (10.0, 80.0, 120.0, 138.0):
        phi = 1e-3
        want = r * r * phi / compliance(r)
        assert float(elastica_contact(r, phi, w).moment_nmm) == pytest.approx(want, rel=5e-5)


def test_the_table_agrees_with_a_direct_boundary_value_solution():
    for r, phi in ((30.0, 0.2), (90.0, 0.1), (125.0, 0.15)):
        direct = solve_elastica(r, phi)
        c = elastica_contact(r, phi)
        assert float(c.moment_nmm) == pytest.approx(direct["moment_nmm"], rel=1e-4)
        assert float(c.contact_s_mm) == pytest.approx(direct["contact_s_mm"], abs=1e-3)
        # the object lies on the solved rod, at distance r from the follicle
        assert math.hypot(direct["x_mm"][-1], direct["y_mm"][-1]) == pytest.approx(r, abs=1e-6)


def test_large_deflection_is_softer_than_linear_theory():
    # the base-moment arm shrinks as the rod bends: below r² φ / C(r), increasingly so
    lin = base_moment_nmm(120.0, np.array([0.05, 0.2]))
    el = elastica_contact(120.0, np.array([0.05, 0.2])).moment_nmm
    rel = el / lin
    assert np.all(rel < 1) and rel[1] < rel[0] - 0.03


def test_signal_grows_with_push_and_falls_with_distance():
    phi = np.linspace(0.001, 0.25, 60)
    m = elastica_contact(100.0, phi).moment_nmm
    assert np.all(np.diff(m) > 0)
    r = np.linspace(5.0, 130.0, 60)
    m = elastica_contact(r, 0.05).moment_nmm
    assert np.all(np.diff(m) < 0)


def test_the_contact_slides_outward_then_slips_off_the_tip():
    phi = np.linspace(0.0, 0.3, 301)
    c = elastica_contact(136.0, phi)
    held = ~c.slipped
    s = c.contact_s_mm[held]
    assert s[0] == 136.0 and np.all(np.diff(s) > 0)  # slides toward the tip while pushed
    assert s[-1] == pytest.approx(140.0, abs=0.05)  # ... until it reaches it
    assert c.slipped[-1] and not c.slipped[:10].any()
    assert np.all(c.moment_nmm[c.slipped] == 0)
    # near the follicle it barely slides; at the tip it slips at once
    assert float(elastica_contact(20.0, 0.2).contact_s_mm) - 20.0 < 0.1
    assert bool(elastica_contact(140.0, 0.001).slipped)


def test_a_slipped_contact_stays_lost_for_the_rest_of_the_whisk():
    phi = np.concatenate([np.linspace(0, 0.2, 50), np.linspace(0.2, 0, 50)])
    m = elastica_whisk_moment_nmm(138.0, phi)
    first_zero = np.flatnonzero((m == 0) & (phi > 0))[0]
    assert first_zero < 50 and np.all(m[first_zero:] == 0)
    assert np.all(m[1:first_zero] > 0)


def test_cantilever_default_gives_the_numbers_it_always_did():
    X, _, _ = synth_contact_set(rng=np.random.default_rng(7), n_whiskers=2, repeats=1)
    assert X.shape == (12, 2, 2400)
    assert float(X.sum()) == 1382.4593200683594
    assert float(np.abs(X).sum()) == 1527.8213195800781
    assert float(X[3, 0, 500]) == 0.047271728515625
    x = whisker_contact(120.0, rng=np.random.default_rng(3))
    assert float(x.sum()) == 99.70132446289062
    y = whisker_contact(120.0, rng=np.random.default_rng(3), law="cantilever")
    assert np.array_equal(x, y)


def test_elastica_contacts_share_the_draws_and_differ_near_the_tip():
    a = whisker_contact(100.0, rng=np.random.default_rng(3), bits=None)
    b = whisker_contact(100.0, rng=np.random.default_rng(3), bits=None, law="elastica")
    pa, pb = np.abs(a).max(), np.abs(b).max()
    assert pb < pa and pb == pytest.approx(pa, rel=0.01)
    tip = whisker_contact(140.0, rng=np.random.default_rng(3), position_jitter_mm=0.0,
                          law="elastica", bits=None)
    assert np.abs(tip).max() < 0.01  # slipped at once: only sensor noise


def test_bad_law_and_bad_inputs_are_errors():
    with pytest.raises(ParameterError, match=r"whisker_law.*cantilever, elastica"):
        whisker_contact(100.0, rng=np.random.default_rng(0), law="beam")
    with pytest.raises(ParameterError, match="r_mm"):
        elastica_contact(150.0, 0.05)
    with pytest.raises(ParameterError, match="phi_rad"):
        elastica_contact(100.0, np.nan)
    with pytest.raises(ParameterError, match="beyond the elastica table"):
        elastica_contact(5.0, 1.5)
