"""The reference implementation: every graded function of the course, under its curriculum name.

It defines what a correct answer is. The grader computes expected values with it in its own
process; students never import it, and their kernels cannot reach it.

>>> from reference import basic_jacobian
>>> basic_jacobian([[0, 0, 0, 0], [0, 1, 0, 0]], "RR", [0.0, 0.0]).shape
(6, 2)
"""

from . import explicit_jacobian, jacobian_frames, representations, rigid_motion, singularities, velocity_propagation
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

#: One module a notebook, in course order. Each module's ``__all__`` lists its graded functions
#: in the order the notebook asks for them; ``exercises/`` declares a task for each (and
#: ``tests/exercises/test_declarations.py`` holds the two to each other).
NOTEBOOK_MODULES = (rigid_motion, velocity_propagation, explicit_jacobian, jacobian_frames, representations,
                    singularities)

__all__ = [
    "ATOL",
    "RTOL",
    "SINGULAR_TOL",
    "NOTEBOOK_MODULES",
    "Robot",
    "RobotFileError",
    "load_robot",
    "dump_robot",
    "fk_all",
    *(name for module in NOTEBOOK_MODULES for name in module.__all__),
]
