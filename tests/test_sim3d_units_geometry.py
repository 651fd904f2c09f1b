"""The SI↔engine helper and the peg/hole geometry (no physics stepping)."""

import math

import numpy as np
import pytest

from peginhole.config import ParameterError
from peginhole.sim import geometry as geo
from peginhole.sim import units


def test_unit_round_trips_and_consistency():
    x = np.array([0.03, -1.5, 2e-5])
    np.testing.assert_allclose(units.from_engine_length(units.to_engine_length(x)), x)
    np.testing.assert_allclose(units.from_engine_force(units.to_engine_force(x)), x)
    np.testing.assert_allclose(units.from_engine_torque(units.to_engine_torque(x)), x)
    # a 1 kg mass under engine gravity weighs 9.81 N once converted back
    assert units.from_engine_force(1.0 * units.engine_gravity()) == pytest.approx(units.GRAVITY)
    # torque = length x force in both unit systems
    f, r = 3.0, 0.2
    assert units.from_engine_torque(units.to_engine_length(r) * units.to_engine_force(f)) == pytest.approx(r * f)
    w = units.from_engine_wrench([10, 0, 0, 100, 0, 0])
    np.testing.assert_allclose(w, [1, 0, 0, 1, 0, 0])


def test_interference_needs_explicit_flag_and_errors_name_parameter():
    with pytest.raises(ParameterError, match="clearance") as e:
        geo.PegHoleGeometry(clearance=-0.00005)
    assert "allow_interference" in str(e.value) and "\n" not in str(e.value)
    g = geo.PegHoleGeometry(clearance=-0.00005, allow_interference=True)
    assert g.hole_radius < g.peg_radius
    with pytest.raises(ParameterError, match="pegs"):
        geo.PegHoleGeometry(pegs=3)
    with pytest.raises(ParameterError, match="chamfer"):
        geo.PegHoleGeometry(chamfer_width=0.02)


@pytest.mark.parametrize("clearance, chamfer", [(1e-3, 1e-3), (2e-5, 1e-3), (4e-5, 0.0), (3e-3, 2e-3)])
def test_facet_section_surfaces_sit_at_nominal_after_margin(clearance, chamfer):
    """The inset hull plus Bullet's margin puts the wall at R, the chamfer on its cone and the
    top at z = 0; no section vertex lies in the free space of the hole."""
    g = geo.PegHoleGeometry(clearance=clearance, chamfer_width=chamfer)
    T = g.hole_depth + geo.FLOOR_THICKNESS
    r_out = g.hole_radius + g.chamfer_width + geo.RIM_WIDTH
    sec = geo.facet_section(g, T, r_out, geo.HULL_MARGIN)
    m = geo.HULL_MARGIN
    R, w, h = g.hole_radius, g.chamfer_width, g.chamfer_height
    assert sec[:, 0].min() == pytest.approx(R + m)  # wall face + margin = R
    assert sec[:, 1].max() == pytest.approx(-m)  # top face + margin = 0
    for r, z in sec:
        assert r >= R + m - 1e-12
        if w > 0 and z > -h:
            # on or behind the chamfer cone, by at least the margin (distance along its normal)
            cone_r = R + w * (1 + z / h)
            beta = math.atan2(w, h)
            assert (r - cone_r) * math.cos(beta) >= m - 1e-9
    if w > 0:
        # the chamfer face of the section, pushed out by the margin, lies on the nominal cone
        beta = math.atan2(w, h)
        c1, c2 = sec[1], sec[2]
        n_out = -np.array([math.cos(beta), -math.sin(beta)])
        for p in (c1 + m * n_out, c2 + m * n_out):
            assert p[0] == pytest.approx(R + w * (1 + p[1] / h), abs=1e-12)


@pytest.mark.parametrize("chamfer", [1e-3, 0.0])
def test_rigid_and_top_sections_split_the_facet_at_the_top_layer(chamfer):
    """The rigid facet ends TOP_TRAVEL below the top face; the compliant top's piece holds the top
    face and the chamfer's top edge; both stay on or behind the nominal surfaces after the margin."""
    g = geo.PegHoleGeometry(chamfer_width=chamfer)
    T = g.hole_depth + geo.FLOOR_THICKNESS
    r_out = g.hole_radius + g.chamfer_width + geo.RIM_WIDTH
    m, L, travel = geo.HULL_MARGIN, geo.TOP_LAYER, geo.TOP_TRAVEL
    rigid = geo.rigid_facet_section(g, T, r_out, m)
    top = geo.top_facet_section(g, r_out, m)
    assert rigid[:, 1].max() == pytest.approx(-travel - m)  # its margin surface TOP_TRAVEL below the top
    assert rigid[:, 1].min() == pytest.approx(-T)
    assert top[:, 1].max() == pytest.approx(-m) and top[:, 1].min() == pytest.approx(-L)
    full = geo.facet_section(g, T, r_out, m)
    # the top piece's outermost chamfer/top vertex is the full section's chamfer-top edge
    edge = full[2] if chamfer > 0 else full[1]
    assert np.min(np.hypot(*(top - edge).T)) < 1e-12
    R, w, h = g.hole_radius, g.chamfer_width, g.chamfer_height
    for r, z in np.vstack([rigid, top]):
        assert r >= R + m - 1e-12
        if w > 0 and z > -h:
            beta = math.atan2(w, h)
            assert (r - (R + w * (1 + z / h))) * math.cos(beta) >= m - 1e-9


def test_peg_hull_support_error_is_small_against_the_tightest_fit():
    g = geo.PegHoleGeometry(clearance=2e-5, peg_collision="hull")
    v = geo.peg_hull_vertices(g)
    r = np.hypot(v[:, 0], v[:, 1])
    assert r.max() == pytest.approx(g.peg_radius - geo.HULL_MARGIN)
    assert g.peg_support_error < 0.25 * g.clearance


def test_dual_pegs_are_200_mm_apart():
    g = geo.PegHoleGeometry(pegs=2)
    assert np.ptp(g.peg_offsets[:, 0]) == pytest.approx(0.200)
