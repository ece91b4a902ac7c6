"""Rigid transforms as 4x4 homogeneous matrices.

Names follow ``T_a_b``: the pose of frame b expressed in frame a.
Quaternions are MuJoCo's (w, x, y, z).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
from numpy.typing import NDArray

Mat4 = NDArray[np.float64]
_I4 = np.eye(4)
_I4.setflags(write=False)


def make(pos: NDArray[np.float64], rot: NDArray[np.float64]) -> Mat4:
    """T from a position (3,) [m] and a rotation matrix (3, 3) or (9,)."""
    T = _I4.copy()
    T[:3, :3] = np.asarray(rot, dtype=float).reshape(3, 3)
    T[:3, 3] = pos
    return T


def from_quat(pos: NDArray[np.float64], quat: NDArray[np.float64]) -> Mat4:
    rot = np.empty(9)
    mujoco.mju_quat2Mat(rot, np.asarray(quat, dtype=float))
    return make(pos, rot)


def quat(T: Mat4) -> NDArray[np.float64]:
    q = np.empty(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(T[:3, :3]).reshape(9))
    return q


def inv(T: Mat4) -> Mat4:
    R = T[:3, :3]
    out = _I4.copy()
    out[:3, :3] = R.T
    out[:3, 3] = -R.T @ T[:3, 3]
    return out


def rot_z(angle: float) -> NDArray[np.float64]:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def translation(x: float, y: float, z: float) -> Mat4:
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def angle_between(Ta: Mat4, Tb: Mat4) -> float:
    """Rotation angle [rad] between the orientations of two transforms."""
    R = Ta[:3, :3].T @ Tb[:3, :3]
    c = (float(R[0, 0] + R[1, 1] + R[2, 2]) - 1.0) / 2.0  # the trace, summed in np.trace's order; scalars in math
    return math.acos(min(1.0, max(-1.0, c)))  # (NumPy's scalar calls cost microseconds: the monitor reads this per look)


def distance(Ta: Mat4, Tb: Mat4) -> float:
    """Translation distance [m] between two transforms."""
    v = Ta[:3, 3] - Tb[:3, 3]
    return math.sqrt(float(v.dot(v)))  # as np.linalg.norm computes it
