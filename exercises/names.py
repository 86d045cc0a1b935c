"""The course's notebooks and their graded functions, by name only, in course order.

What :data:`exercises.catalog.EXERCISES` declares, without what it takes to import it (the
exercises' cases and checks, the reference, SymPy): for the commands that only need the names
(reading submissions, ``jgrade similarity``). ``tests/similarity/test_similarity_speed.py``
holds the two to each other: a notebook or task added to the catalogue is added here too.

Examples
--------
>>> NOTEBOOKS["01_rigid_motion"][:2]
('skew', 'unskew')
"""

from __future__ import annotations

#: ``{notebook: (graded function, ...)}``, the notebooks and each one's functions in course order.
NOTEBOOKS: dict[str, tuple[str, ...]] = {
    "01_rigid_motion": ("skew", "unskew", "point_velocity", "point_velocity_in_base"),
    "02_velocity_propagation": ("propagate_velocities", "tip_twist"),
    "03_explicit_jacobian": ("jacobian_by_differentiation", "p_in_vectors", "basic_jacobian"),
    "04_jacobian_frames": ("change_jacobian_frame", "skew_in_frame", "end_effector_jacobian", "tool_jacobian"),
    "05_representations": ("E_position", "E_rotation", "analytic_jacobian", "representation_singular"),
    "06_singularities": ("jacobian_determinant", "singular_conditions", "is_singular", "lost_direction",
                         "manipulability"),
}
#: ``{notebook: title}``, each notebook's title as its exercise gives it.
TITLES: dict[str, str] = {
    "01_rigid_motion": "Skew matrices and rigid motion",
    "02_velocity_propagation": "Velocity propagation",
    "03_explicit_jacobian": "The explicit Jacobian and the p_in trick",
    "04_jacobian_frames": "Jacobians in other frames, and at the end-effector",
    "05_representations": "Representations: E_p, E_r and the analytic Jacobian",
    "06_singularities": "Singularities",
}
