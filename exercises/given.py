# Given helpers: ready to use, not graded. Do not edit this cell.
#
#   fk_all(dh, joint_types, q)  ->  (n, 4, 4) stack of the transforms ^0_iT, i = 1..n
#   draw_robot(dh, joint_types, q, ...)  ->  a 3-D picture of the arm with its frames
#   draw_planar(dh, joint_types, q, ...)  ->  the same seen from above (for planar arms)
#
# Robots use Craig's modified Denavit-Hartenberg convention: row i-1 of `dh` is
# [alpha_{i-1}, a_{i-1}, d_i, theta_i] and T_{i-1,i} = RotX(alpha) TransX(a) RotZ(theta) TransZ(d).
import numpy as np


def dh_transform(alpha, a, d, theta):
    """The (4, 4) transform from frame i-1 to frame i for one modified DH row."""
    ca, sa, ct, st = np.cos(alpha), np.sin(alpha), np.cos(theta), np.sin(theta)
    rot_x = np.array([[1, 0, 0, 0], [0, ca, -sa, 0], [0, sa, ca, 0], [0, 0, 0, 1.0]])
    trans_x = np.array([[1, 0, 0, a], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    rot_z = np.array([[ct, -st, 0, 0], [st, ct, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    trans_z = np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, d], [0, 0, 0, 1.0]])
    return rot_x @ trans_x @ rot_z @ trans_z


def fk_all(dh, joint_types, q):
    """Forward kinematics of every frame: T[i-1] is ^0_iT, the pose of frame i in the base frame.

    A revolute joint adds q[i-1] to theta_i; a prismatic joint adds it to d_i.
    T[i-1][:3, :3] holds frame i's axes (its z axis is joint i's axis) and T[i-1][:3, 3] is p_0i.
    """
    dh = np.asarray(dh, dtype=float).reshape(-1, 4)
    q = np.asarray(q, dtype=float).reshape(-1)
    T = np.eye(4)
    frames = []
    for (alpha, a, d, theta), kind, qi in zip(dh, joint_types, q):
        if kind == "R":
            theta = theta + qi
        else:
            d = d + qi
        T = T @ dh_transform(alpha, a, d, theta)
        frames.append(T)
    return np.array(frames)


def draw_robot(dh, joint_types, q, ax=None, tool=None, axis_length=0.15, title=None):
    """Draw the arm in 3-D: links as a grey line, each frame's x, y, z axes in red, green, blue,
    revolute joints as circles and prismatic joints as squares. Returns the matplotlib axes."""
    import matplotlib.pyplot as plt

    T = np.concatenate([np.eye(4)[None], fk_all(dh, joint_types, q)])
    if tool is not None:
        T = np.concatenate([T, (T[-1] @ np.asarray(tool, dtype=float))[None]])
    if ax is None:
        ax = plt.figure(figsize=(5, 5)).add_subplot(projection="3d")
    p = T[:, :3, 3]
    ax.plot(p[:, 0], p[:, 1], p[:, 2], color="0.4", linewidth=3, zorder=1)
    for i, Ti in enumerate(T):
        for k, colour in enumerate("rgb"):
            tip = Ti[:3, 3] + axis_length * Ti[:3, k]
            ax.plot(*zip(Ti[:3, 3], tip), color=colour, linewidth=1.5)
        if 1 <= i <= len(joint_types):
            marker = "o" if joint_types[i - 1] == "R" else "s"
            ax.scatter(*Ti[:3, 3], s=60, marker=marker, color="black", zorder=3)
            ax.text(*(Ti[:3, 3] + 0.03), f"{i}", fontsize=9)
    span = max(float(np.ptp(p, axis=0).max()), 4 * axis_length) / 2 + axis_length
    centre = (p.max(axis=0) + p.min(axis=0)) / 2
    ax.set_xlim(centre[0] - span, centre[0] + span)
    ax.set_ylim(centre[1] - span, centre[1] + span)
    ax.set_zlim(centre[2] - span, centre[2] + span)
    ax.set_xlabel("x0")
    ax.set_ylabel("y0")
    ax.set_zlabel("z0")
    if title:
        ax.set_title(title)
    return ax


def draw_planar(dh, joint_types, q, ax=None, tool=None, title=None):
    """Draw the arm seen from above (the x0-y0 plane), for arms that move in that plane.
    Returns the matplotlib axes and the (n+1 or n+2, 2) array of the points drawn."""
    import matplotlib.pyplot as plt

    T = np.concatenate([np.eye(4)[None], fk_all(dh, joint_types, q)])
    if tool is not None:
        T = np.concatenate([T, (T[-1] @ np.asarray(tool, dtype=float))[None]])
    if ax is None:
        ax = plt.figure(figsize=(5, 5)).add_subplot()
    p = T[:, :2, 3]
    ax.plot(p[:, 0], p[:, 1], "-", color="0.4", linewidth=4, zorder=1)
    ax.scatter(p[1 : len(joint_types) + 1, 0], p[1 : len(joint_types) + 1, 1], s=70, color="black", zorder=3)
    ax.scatter(p[-1:, 0], p[-1:, 1], s=70, marker="*", color="tab:orange", zorder=4)
    ax.set_aspect("equal")
    ax.grid(True, alpha=0.3)
    ax.set_xlabel("x0 [m]")
    ax.set_ylabel("y0 [m]")
    if title:
        ax.set_title(title)
    return ax, p
