"""The hidden-case generators: seeded, covering what the curriculum promises, singular where they say."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from collections import Counter

import numpy as np
import pytest

from exercises.cases import (
    random_matrix_of_rank,
    random_position_coordinates,
    random_robot_case,
    random_rotation,
    random_rotation_coordinates,
    robot_cases,
)
from reference import basic_jacobian, representation_singular


def _digest(seed: int) -> str:
    cases = robot_cases(np.random.default_rng(seed), 15)
    return json.dumps([[c.robot.dh.tolist(), c.robot.joint_types, c.robot.tool.tolist(), c.q.tolist(), c.qd.tolist()]
                       for c in cases])


def test_same_seed_same_cases_even_in_another_process():
    here = _digest(1234)
    code = "import sys; sys.path.insert(0, '.'); from tests.exercises.test_cases import _digest; print(_digest(1234))"
    there = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert here == there
    assert _digest(1235) != here


def test_robot_cases_cover_the_curriculum_list():
    rng = np.random.default_rng(7)
    cases = [c for _ in range(30) for c in robot_cases(rng, 20)]
    tags = Counter(t for c in cases for t in c.tags)
    for n in range(2, 8):
        assert tags[f"n={n}"] > 0
    for t in ("R", "P", "mixed", "random", "zero", "singular", "tool", "no-tool", "aligned-wrist", "coincident-axes"):
        assert tags[t] > 0, t
    rows = np.vstack([c.robot.dh for c in cases])
    special = np.isclose(rows[:, 0][:, None], [0.0, math.pi / 2, -math.pi / 2]).any(axis=1)
    assert special.any() and (~special).any(), "alpha both special and general"
    for col in (1, 2, 3):  # a, d, theta offsets: zero and non-zero
        assert (rows[:, col] == 0).any() and (rows[:, col] != 0).any()
    zero = [c for c in cases if "zero" in c.tags]
    assert all(np.all(c.q == 0) for c in zero)


@pytest.mark.parametrize("joints", ["R", "P", "mixed"])
def test_singular_configurations_are_exactly_singular(joints):
    rng = np.random.default_rng(11)
    for _ in range(150):
        c = random_robot_case(rng, joints=joints, configuration="singular")
        J = basic_jacobian(c.robot.dh, c.robot.joint_types, c.q)
        s = np.linalg.svd(J, compute_uv=False)
        assert s[-1] < 1e-9 * max(1.0, s[0]), (c.tags, s)


def test_random_configurations_of_generic_robots_are_mostly_regular():
    rng = np.random.default_rng(12)
    regular = 0
    for _ in range(100):
        c = random_robot_case(rng, joints="R", configuration="random", n=int(rng.integers(2, 7)))
        s = np.linalg.svd(basic_jacobian(c.robot.dh, c.robot.joint_types, c.q), compute_uv=False)
        regular += s[-1] > 1e-6
    assert regular > 60


def test_rotations_are_rotations_and_include_identity_and_half_turns():
    rng = np.random.default_rng(3)
    for kind in ("uniform", "identity", "half_turn"):
        for _ in range(20):
            R = random_rotation(rng, kind)
            np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
            assert abs(np.linalg.det(R) - 1) < 1e-12
            if kind == "half_turn":
                np.testing.assert_allclose(R, R.T, atol=1e-12)
                assert abs(np.trace(R) + 1) < 1e-12  # angle pi
    # uniform: the mean of many rotations is near zero (Haar measure)
    mean = np.mean([random_rotation(rng) for _ in range(4000)], axis=0)
    assert np.abs(mean).max() < 0.05


def test_coordinates_stay_where_the_curriculum_says():
    rng = np.random.default_rng(4)
    for _ in range(200):
        rho = random_position_coordinates(rng, "cylindrical")[0]
        r, theta, _ = random_position_coordinates(rng, "spherical")
        assert rho >= 0.1 and r >= 0.1 and abs(math.sin(theta)) >= 0.1 - 1e-12
        for kind in ("euler_zyz", "euler_zyx"):
            assert not representation_singular(kind, random_rotation_coordinates(rng, kind))
            assert representation_singular(kind, random_rotation_coordinates(rng, kind, singular=True))
        qn = random_rotation_coordinates(rng, "quaternion")
        assert abs(np.linalg.norm(qn) - 1) < 1e-12
        R = random_rotation_coordinates(rng, "direction_cosines").reshape(3, 3, order="F")
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)


def test_matrix_of_rank():
    rng = np.random.default_rng(5)
    for m, n, r in [(2, 2, 1), (3, 5, 2), (6, 7, 5), (4, 4, 4)]:
        s = np.linalg.svd(random_matrix_of_rank(rng, m, n, r), compute_uv=False)
        assert np.sum(s > 1e-9) == r
