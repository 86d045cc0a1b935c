"""The reference implementation: every graded function of the course, under its curriculum name.

It defines what a correct answer is. The grader computes expected values with it in its own
process; students never import it, and their kernels cannot reach it.

>>> from reference import basic_jacobian
>>> basic_jacobian([[0, 0, 0, 0], [0, 1, 0, 0]], "RR", [0.0, 0.0]).shape
(6, 2)
"""

from .conventions import ATOL, RTOL, SINGULAR_TOL
from .explicit_jacobian import basic_jacobian, jacobian_by_differentiation, p_in_vectors
from .jacobian_frames import change_jacobian_frame, end_effector_jacobian, skew_in_frame, tool_jacobian
from .representations import E_position, E_rotation, analytic_jacobian, representation_singular
from .rigid_motion import point_velocity, point_velocity_in_base, skew, unskew
from .robot import Robot, RobotFileError, dump_robot, fk_all, load_robot
from .singularities import (
    is_singular,
    jacobian_determinant,
    lost_direction,
    manipulability,
    singular_conditions,
)
from .velocity_propagation import propagate_velocities, tip_twist

#: Graded functions by notebook, in the order the notebooks ask for them.
GRADED = {
    "01_rigid_motion": ("skew", "unskew", "point_velocity", "point_velocity_in_base"),
    "02_velocity_propagation": ("propagate_velocities", "tip_twist"),
    "03_explicit_jacobian": ("jacobian_by_differentiation", "p_in_vectors", "basic_jacobian"),
    "04_jacobian_frames": ("change_jacobian_frame", "skew_in_frame", "end_effector_jacobian", "tool_jacobian"),
    "05_representations": ("E_position", "E_rotation", "analytic_jacobian", "representation_singular"),
    "06_singularities": ("jacobian_determinant", "singular_conditions", "is_singular", "lost_direction", "manipulability"),
}

__all__ = [
    "ATOL",
    "RTOL",
    "SINGULAR_TOL",
    "GRADED",
    "Robot",
    "RobotFileError",
    "load_robot",
    "dump_robot",
    "fk_all",
    *(name for names in GRADED.values() for name in names),
]
