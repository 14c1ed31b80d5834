"""Rigid-body kinematics of multi-sphere clumps, vectorised over bodies (SI units).

Quaternions are ``(w, x, y, z)`` and rotate the body (principal) frame into the
space frame. The time integration follows LIGGGHTS 3.8's ``fix multisphere``
(itself LAMMPS' original ``fix rigid``): a velocity-Verlet half kick of the
linear and angular momentum, a full drift of the centre of mass, and the
quaternion advanced a full step by Richardson iteration (Omelyan-free, second
order) from the half-step angular momentum.

References
----------
.. [1] LIGGGHTS-PUBLIC 3.8, ``src/fix_multisphere.cpp`` (``initial_integrate``,
   ``final_integrate``) and ``src/math_extra.cpp`` (``richardson``).
.. [2] D. C. Rapaport, *The Art of Molecular Dynamics Simulation*, 2nd ed.,
   CUP 2004, §8.2 (quaternion equations of motion dq/dt = ½ ω q).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "angmom_to_omega",
    "normalize",
    "quat_from_matrix",
    "quat_multiply",
    "quat_to_matrix",
    "richardson",
    "vec_quat",
]

Array = NDArray[np.float64]


def normalize(q: Array) -> Array:
    """Unit quaternions, (n, 4) -> (n, 4)."""
    return q / np.sqrt(np.einsum("ij,ij->i", q, q))[:, None]


def quat_to_matrix(q: Array) -> Array:
    """Rotation matrices (n, 3, 3) of unit quaternions (n, 4); columns are the
    body axes e_x, e_y, e_z in the space frame."""
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    r = np.empty((q.shape[0], 3, 3))
    r[:, 0, 0] = w * w + x * x - y * y - z * z
    r[:, 1, 0] = 2.0 * (x * y + w * z)
    r[:, 2, 0] = 2.0 * (x * z - w * y)
    r[:, 0, 1] = 2.0 * (x * y - w * z)
    r[:, 1, 1] = w * w - x * x + y * y - z * z
    r[:, 2, 1] = 2.0 * (y * z + w * x)
    r[:, 0, 2] = 2.0 * (x * z + w * y)
    r[:, 1, 2] = 2.0 * (y * z - w * x)
    r[:, 2, 2] = w * w - x * x - y * y + z * z
    return r


def quat_from_matrix(m: NDArray[np.float64]) -> NDArray[np.float64]:
    """Unit quaternion (4,) of one proper rotation matrix (3, 3) (Shepperd's method)."""
    m = np.asarray(m, dtype=float)
    tr = np.trace(m)
    q: list[float]
    if tr > 0.0:
        s = 2.0 * np.sqrt(1.0 + tr)
        q = [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [(m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s]
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = [(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = [(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s]
    qa = np.asarray(q, dtype=float)
    return qa / np.linalg.norm(qa)


def quat_multiply(a: Array, b: Array) -> Array:
    """Hamilton products a b of (n, 4) quaternions."""
    aw, ax, ay, az = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    bw, bx, by, bz = b[..., 0], b[..., 1], b[..., 2], b[..., 3]
    return np.stack([
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    ], axis=-1)


def vec_quat(w: Array, q: Array) -> Array:
    """Product (0, w) q of pure quaternions (n, 3) with quaternions (n, 4)."""
    out = np.empty_like(q)
    out[:, 0] = -(w[:, 0] * q[:, 1] + w[:, 1] * q[:, 2] + w[:, 2] * q[:, 3])
    out[:, 1] = q[:, 0] * w[:, 0] + w[:, 1] * q[:, 3] - w[:, 2] * q[:, 2]
    out[:, 2] = q[:, 0] * w[:, 1] + w[:, 2] * q[:, 1] - w[:, 0] * q[:, 3]
    out[:, 3] = q[:, 0] * w[:, 2] + w[:, 0] * q[:, 2] - w[:, 1] * q[:, 1]
    return out


def angmom_to_omega(angmom: Array, rot: Array, moments: Array) -> Array:
    """Space-frame angular velocity ω = Σ_k (L·e_k)/I_k e_k [rad/s].

    ``angmom`` (n, 3) [kg m²/s], ``rot`` (n, 3, 3) with columns e_k,
    ``moments`` (n, 3) principal moments [kg m²]; a zero moment gives no
    rotation about that axis (as LAMMPS' ``angmom_to_omega``).
    """
    body = np.einsum("nki,nk->ni", rot, angmom)  # L in the body frame
    with np.errstate(divide="ignore", invalid="ignore"):
        wb = np.where(moments > 0.0, body / moments, 0.0)
    return np.einsum("nik,nk->ni", rot, wb)


def richardson(q: Array, angmom: Array, omega: Array, moments: Array,
               dt: float) -> tuple[Array, Array]:
    """Advance quaternions a full step ``dt`` by Richardson iteration.

    Integrates dq/dt = ½ ω q once with one step and once with two half
    steps (ω re-evaluated from the half-step angular momentum ``angmom`` at the
    mid-point orientation) and returns (2 q_half - q_full, normalised; ω at the
    mid-point), as ``MathExtra::richardson`` with dtq = dt/2 [1].
    """
    dtq = 0.5 * dt
    wq = vec_quat(omega, q)
    qfull = normalize(q + dtq * wq)
    qhalf = normalize(q + 0.5 * dtq * wq)
    w_mid = angmom_to_omega(angmom, quat_to_matrix(qhalf), moments)
    qhalf = normalize(qhalf + 0.5 * dtq * vec_quat(w_mid, qhalf))
    return normalize(2.0 * qhalf - qfull), w_mid
