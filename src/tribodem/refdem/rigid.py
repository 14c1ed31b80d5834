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


def _rotation_tensor() -> Array:
    """C (16, 9) with R(q).ravel() = (q ⊗ q).ravel() @ C for unit q = (w, x, y, z)."""
    c = np.zeros((4, 4, 3, 3))
    w, x, y, z = range(4)
    for i, sign in ((w, 1), (x, 1), (y, -1), (z, -1)):
        c[i, i, 0, 0] = sign
    for i, sign in ((w, 1), (x, -1), (y, 1), (z, -1)):
        c[i, i, 1, 1] = sign
    for i, sign in ((w, 1), (x, -1), (y, -1), (z, 1)):
        c[i, i, 2, 2] = sign
    for a, b, row, col, sign in (
        (x, y, 1, 0, 1),
        (w, z, 1, 0, 1),
        (x, z, 2, 0, 1),
        (w, y, 2, 0, -1),
        (x, y, 0, 1, 1),
        (w, z, 0, 1, -1),
        (y, z, 2, 1, 1),
        (w, x, 2, 1, 1),
        (x, z, 0, 2, 1),
        (w, y, 0, 2, 1),
        (y, z, 1, 2, 1),
        (w, x, 1, 2, -1),
    ):
        c[a, b, row, col] += sign  # 2 (q_a q_b) split over (a, b) and (b, a)
        c[b, a, row, col] += sign
    return c.reshape(16, 9)


_ROT = _rotation_tensor()


def quat_to_matrix(q: Array) -> Array:
    """Rotation matrices (n, 3, 3) of unit quaternions (n, 4); columns are the
    body axes e_x, e_y, e_z in the space frame."""
    qq = (q[:, :, None] * q[:, None, :]).reshape(-1, 16)
    return (qq @ _ROT).reshape(-1, 3, 3)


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
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def _vec_quat_tensor() -> Array:
    """D (12, 4) with ((0, w) q).ravel() = (w ⊗ q).ravel() @ D."""
    d = np.zeros((3, 4, 4))
    for k in range(3):
        d[k, k + 1, 0] = -1.0  # -w·q_v
        d[k, 0, k + 1] = 1.0  # q_0 w
    for i, j, k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        d[i, j + 1, k + 1] = 1.0  # (w × q_v)_k = w_i q_j - w_j q_i
        d[j, i + 1, k + 1] = -1.0
    return d.reshape(12, 4)


_VQ = _vec_quat_tensor()


def vec_quat(w: Array, q: Array) -> Array:
    """Product (0, w) q of pure quaternions (n, 3) with quaternions (n, 4)."""
    return (w[:, :, None] * q[:, None, :]).reshape(-1, 12) @ _VQ


def angmom_to_omega(angmom: Array, rot: Array, moments: Array) -> Array:
    """Space-frame angular velocity ω = Σ_k (L·e_k)/I_k e_k [rad/s].

    ``angmom`` (n, 3) [kg m²/s], ``rot`` (n, 3, 3) with columns e_k,
    ``moments`` (n, 3) principal moments [kg m²]; a zero moment gives no
    rotation about that axis (as LAMMPS' ``angmom_to_omega``).
    """
    body = np.einsum("nki,nk->ni", rot, angmom)  # L in the body frame
    return np.einsum("nik,nk->ni", rot, body * inverse_moments(moments))


def inverse_moments(moments: Array) -> Array:
    """1/I_k, and 0 where I_k = 0 (no rotation about that axis)."""
    out = np.zeros_like(moments)
    np.divide(1.0, moments, out=out, where=moments > 0.0)
    return out


def richardson(
    q: Array, angmom: Array, omega: Array, moments: Array, dt: float
) -> tuple[Array, Array]:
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
