"""Whitney's quasi-static formulas (``peginhole.sim.quasistatic``) against hand-computed cases and
against the constructions and force balances they are derived from."""

from __future__ import annotations

import math

import numpy as np
import pytest

from peginhole.sim import quasistatic as qs

MM = 1e-3


def test_two_point_depth_hand_computed_cases():
    # D = 30.2 mm, d = 30 mm, theta = 0.01 rad, c = 1 mm:
    # l = (30.2 - 30 cos 0.01) / sin 0.01 = 0.2014999875 / 0.0099998333 = 20.150335 mm
    # z2 = 1 + l cos 0.01 - 15 sin 0.01 = 1 + 20.149327 - 0.149998 = 20.999330 mm
    assert qs.two_point_length(30.2 * MM, 30 * MM, 0.01) == pytest.approx(20.150335 * MM, rel=1e-6)
    assert qs.two_point_depth(30.2 * MM, 30 * MM, 0.01, 1 * MM) == pytest.approx(20.999330 * MM, rel=1e-6)
    # D = 31 mm, d = 30 mm, theta = 5 deg (sin 0.0871557, cos 0.9961947), c = 1 mm:
    # l = (31 - 29.885841) / 0.0871557 = 12.78354 mm; z2 = 1 + 12.73489 - 1.30734 = 12.42756 mm
    assert qs.two_point_length(31 * MM, 30 * MM, math.radians(5)) == pytest.approx(12.78354 * MM, rel=1e-5)
    assert qs.two_point_depth(31 * MM, 30 * MM, math.radians(5), 1 * MM) == pytest.approx(12.42756 * MM, rel=1e-5)
    # the brief form (D - d cos th)/tan th + c - r sin th is the same number
    th = math.radians(5)
    assert qs.two_point_depth(31 * MM, 30 * MM, th, 1 * MM) == pytest.approx(
        (31 - 30 * math.cos(th)) / math.tan(th) * MM + 1 * MM - 15 * MM * math.sin(th), rel=1e-12)


def _peg(z_tip: float, theta: float, D: float, d: float, c: float, rho: float = 0.0):
    """The peg's tip centre placed with its trailing corner (round) touching the wall at -D/2."""
    r = d / 2
    u = np.array([math.sin(theta), math.cos(theta)])  # axis, up
    n = np.array([math.cos(theta), -math.sin(theta)])  # towards the leading side
    # corner round centre = tip - (r - rho) n + rho u must be rho from the wall x = -D/2
    x_tip = -D / 2 + rho + (r - rho) * n[0] - rho * u[0]
    return np.array([x_tip, -z_tip]), u, n


@pytest.mark.parametrize("clearance_mm, theta_deg", [(1.0, 3.0), (0.2, 1.0), (0.04, 0.3), (0.02, 0.1)])
@pytest.mark.parametrize("rho", [0.0, 0.1 * MM])
def test_two_point_depth_is_the_construction(clearance_mm, theta_deg, rho):
    """Placing the peg at the formula's depth, with its trailing corner on one wall, puts its leading
    side exactly on the mouth edge (its round) of the other wall."""
    D, d, c, th = (30 + clearance_mm) * MM, 30 * MM, 1 * MM, math.radians(theta_deg)
    beta = math.radians(45)
    z = float(qs.two_point_depth(D, d, th, c, rho=rho, chamfer_angle=beta))
    tip, u, n = _peg(z, th, D, d, c, rho)
    edge = np.array([D / 2 + rho, -(c + rho * math.tan(beta / 2))])  # centre of the edge round
    side_point = tip + (d / 2) * n  # a point of the leading side line
    dist = float(np.dot(edge - side_point, n))  # edge centre's distance beyond the side line
    assert dist == pytest.approx(rho, abs=1e-12)


def test_edge_rounds_put_the_stall_141_percent_of_rho_deeper_at_small_tilt():
    D, d, c, rho = 30.2 * MM, 30 * MM, 1 * MM, 0.1 * MM
    th = math.radians(0.5)
    extra = qs.two_point_depth(D, d, th, c, rho=rho) - qs.two_point_depth(D, d, th, c)
    assert extra == pytest.approx(rho * (math.cos(th) - math.sin(th) + math.tan(math.radians(22.5))), rel=1e-9)
    assert extra == pytest.approx(0.1405 * MM, abs=0.001 * MM)


def test_tilt_for_a_depth_inverts_the_depth_and_refuses_impossible_depths():
    D, d = 30.2 * MM, 30 * MM
    for l in (4 * MM, 10 * MM, 25 * MM):
        th = float(qs.tilt_for_two_point_length(D, d, l))
        assert qs.two_point_length(D, d, th) == pytest.approx(l, rel=1e-9)
        assert 0 < th < math.acos(d / D)  # the smaller root
    with pytest.raises(ValueError, match="below the shallowest two-point depth"):
        qs.tilt_for_two_point_length(31 * MM, 30 * MM, 5 * MM)  # sqrt(31^2 - 30^2) = 7.8 mm
    with pytest.raises(ValueError, match="positive clearance"):
        qs.two_point_length(30 * MM, 30 * MM, 0.01)
    with pytest.raises(ValueError, match="theta"):
        qs.two_point_depth(30.2 * MM, 30 * MM, 0.0)


def test_jamming_parallelogram_corners_for_a_known_case():
    # mu = 0.5, lambda = 2: F_x/F_z = -+1/mu = -+2; M/(r F_z) = 1, 1 + 2 lambda = 5, -1, -5
    np.testing.assert_allclose(qs.jamming_parallelogram(0.5, 2.0), [[-2, 1], [-2, 5], [2, -1], [2, -5]])
    # the corners lie on the two-point lines
    assert qs.two_point_line(-2.0, 0.5, 2.0, side=-1) == pytest.approx(1.0)
    assert qs.two_point_line(2.0, 0.5, 2.0, side=-1) == pytest.approx(-5.0)
    assert qs.two_point_line(-2.0, 0.5, 2.0, side=1) == pytest.approx(5.0)
    assert qs.two_point_line(2.0, 0.5, 2.0, side=1) == pytest.approx(-1.0)


def test_two_point_line_is_the_force_balance_of_sliding():
    """On the line, normal forces f1 (tip corner, +x on the peg) and f2 (mouth, -x) with friction
    mu f1, mu f2 up the wall balance the applied (F_x, -F_z, M) with both f >= 0."""
    mu, r, l = 0.4, 15 * MM, 20 * MM
    D = 2 * r
    lam = l / (mu * D)
    for a in (-2.0, -0.5, 0.0, 1.0, 2.4):  # F_x/F_z within +-1/mu = +-2.5
        b = float(qs.two_point_line(a, mu, lam))
        Fz, Fx, M = 1.0, a, b * r
        f1, f2 = 0.5 * (1 / mu - a), 0.5 * (1 / mu + a)
        assert f1 >= 0 and f2 >= 0
        assert Fx + f1 - f2 == pytest.approx(0.0, abs=1e-12)
        assert -Fz + mu * f1 + mu * f2 == pytest.approx(0.0, abs=1e-12)
        # moments about the tip centre (p_x f_z - p_z f_x): corner at (-r, 0), mouth at (r, l)
        assert M + (-r * mu * f1) + (r * mu * f2 + l * f2) == pytest.approx(0.0, abs=1e-12)


def test_slides_inside_and_jams_outside():
    mu, lam = 0.5, 1.5
    assert qs.slides(0.0, 0.0, mu, lam)
    assert not qs.slides(0.0, lam + 0.01, mu, lam) and not qs.slides(0.0, -lam - 0.01, mu, lam)
    assert not qs.slides(1 / mu + 0.01, -1.5, mu, lam)
    # band of M/(r F_z) at F_x/F_z = -1: [-1.5 + 1.25, 1.5 + 1.25] = [-0.25, 2.75]; at +1: [-2.75, 0.25]
    grid = np.array(qs.slides([-1.0, -1.0, 1.0, 1.0], [-0.5, 0.0, 0.0, 0.5], mu, lam))
    assert grid.tolist() == [False, True, True, False]


def test_wedging_condition_is_the_friction_cone_of_the_contact_line():
    """With no applied wrench, f1 = f2 = f and the frictions t2 = -t1 = l f / (2 r) balance
    (moment about the tip); they fit in the cones iff l <= mu D."""
    D, mu = 30 * MM, 0.5
    for l in (5 * MM, 14.9 * MM, 15.1 * MM, 25 * MM):
        t_over_f = l / D
        assert bool(qs.can_wedge(l, mu, D)) == (t_over_f < mu)
    assert qs.wedging_lambda(7.5 * MM, 0.5, D) == pytest.approx(0.5)
