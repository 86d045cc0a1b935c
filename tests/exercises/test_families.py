"""The notebook 06 families: their closed forms against the reference, and their singular sets."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from exercises.checks import compare
from exercises.families import FAMILIES, make_family
from reference import jacobian_determinant, singular_conditions, tool_jacobian


@pytest.mark.parametrize("name", list(FAMILIES))
def test_closed_form_jacobian_matches_the_dh_robot(name):
    """The family's hand-written Jacobian and the reference's geometric one agree (two methods)."""
    rng = np.random.default_rng(20)
    for _ in range(3):
        fam = make_family(name, rng)
        for _ in range(5):
            q = rng.uniform(-np.pi, np.pi, size=fam.n)
            J = tool_jacobian(fam.robot.dh, fam.robot.joint_types, q, fam.robot.tool[:3, 3])
            np.testing.assert_allclose(J[list(fam.row_index)], fam.jacobian_at(q), atol=1e-12)


def test_the_elbow_jacobian_is_its_wrist_position_differentiated_with_its_lengths():
    """The elbow's Jacobian is differentiated once with its lengths as symbols and then given each
    member's lengths: it must be the very Matrix (same expression trees, so the same cases and the
    same expected values) that differentiating the member's own position gives."""
    rng = np.random.default_rng(22)
    for _ in range(40):
        fam = make_family("elbow_3r", rng)
        l1, l2, l3 = fam.lengths["l1"], fam.lengths["l2"], fam.lengths["l3"]
        q1, q2, q3 = fam.q
        reach = l2 * sp.cos(q2) + l3 * sp.cos(q2 + q3)
        p = sp.Matrix([sp.cos(q1) * reach, sp.sin(q1) * reach, l1 + l2 * sp.sin(q2) + l3 * sp.sin(q2 + q3)])
        assert sp.srepr(fam.jacobian) == sp.srepr(p.jacobian(fam.q))
        assert fam.conditions[1] == reach


@pytest.mark.parametrize("name", list(FAMILIES))
def test_determinant_vanishes_exactly_on_the_known_sets(name):
    rng = np.random.default_rng(21)
    fam = make_family(name, rng)
    det = sp.lambdify(fam.q, fam.jacobian.det(), "math")
    for which in range(len(fam.conditions)):
        for _ in range(10):
            q = fam.singular_configuration(rng, which)
            assert abs(det(*q)) < 1e-12
            assert np.linalg.svd(fam.jacobian_at(q), compute_uv=False)[-1] < 1e-12
    for _ in range(20):
        assert abs(det(*fam.random_configuration(rng))) > 1e-3


@pytest.mark.parametrize("name", list(FAMILIES))
def test_reference_singular_conditions_find_exactly_the_known_sets(name):
    rng = np.random.default_rng(22)
    fam = make_family(name, rng)
    expected = {
        "symbols": [s.name for s in fam.q],
        "det": fam.jacobian.det(),
        "singular_points": [fam.singular_configuration(rng, w).tolist() for w in range(len(fam.conditions)) for _ in range(4)],
        "regular_points": [fam.random_configuration(rng).tolist() for _ in range(6)],
    }
    ok, message = compare("zero_sets", expected, singular_conditions(fam.jacobian, list(fam.q)))
    assert ok, message
    # and the closed-form conditions themselves pass the same check (the check is not vacuous:)
    assert compare("zero_sets", expected, list(fam.conditions))[0]
    if len(fam.conditions) > 1:
        assert not compare("zero_sets", expected, list(fam.conditions[:1]))[0]
    assert not compare("zero_sets", expected, [*fam.conditions, sp.cos(fam.q[0])])[0]
    assert sp.simplify(jacobian_determinant(fam.jacobian) - fam.jacobian.det()) == 0
