"""``jgrade demo``: show the course's main job on bundled material."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import reference
from reference import basic_jacobian, fk_all, is_singular, load_robot, manipulability, tool_jacobian

ROBOTS = Path(__file__).resolve().parent.parent / "exercises" / "robots"


def main(*, robots_dir: Path = ROBOTS) -> int:
    """Show the reference at work on each bundled robot: its pose, Jacobian and singularity."""
    np.set_printoptions(precision=4, suppress=True, linewidth=100)
    for path in sorted(robots_dir.glob("*.json")):
        robot = load_robot(path)
        q = np.linspace(0.2, 0.2 * robot.n, robot.n)
        T = fk_all(robot.dh, robot.joint_types, q)
        J0 = basic_jacobian(robot.dh, robot.joint_types, q)
        J_tool = tool_jacobian(robot.dh, robot.joint_types, q, robot.tool[:3, 3])
        print(f"== {robot.name} ({robot.joint_types}) at q = {q}")
        print(f"frame {robot.n} origin in frame 0: {T[-1][:3, 3]}")
        print("basic Jacobian J0 (rows vx vy vz wx wy wz):")
        print(J0)
        print(f"tool point Jacobian, first row: {J_tool[0]}")
        rows = np.flatnonzero(np.abs(J_tool).sum(axis=1) > 1e-12)[: robot.n]  # the rows it can move
        names = " ".join(np.array(["vx", "vy", "vz", "wx", "wy", "wz"])[rows])
        print(f"singular: {is_singular(J_tool)}; manipulability in ({names}): {manipulability(J_tool[rows]):.4g}\n")
    print(f"{len(reference.GRADED)} notebooks, {sum(map(len, reference.GRADED.values()))} graded functions in reference/")
    return 0
