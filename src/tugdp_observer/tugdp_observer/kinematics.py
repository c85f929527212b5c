"""3-DOF kinematics shared by every core (Fossen 2011, ch. 2): NED world frame, FRD body frame.

eta = [x (m), y (m), psi (rad)] in NED; nu = [u (m/s), v (m/s), r (rad/s)] in body FRD.
No rclpy here.
"""
from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from tugdp_common.validate import all_finite

Vec = NDArray[np.float64]
Mat = NDArray[np.float64]


def ssa(angle: float) -> float:
    """Smallest signed angle: wrap to [-pi, pi) (rad)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def R(psi: float) -> Mat:
    """Rotation body FRD -> NED about z, eq. (2): eta_dot = R(psi) nu."""
    c, s = math.cos(psi), math.sin(psi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def S(r: float) -> Mat:
    """Skew-symmetric matrix of eq. (17): R_dot = R S(r)."""
    return np.array([[0.0, -r, 0.0], [r, 0.0, 0.0], [0.0, 0.0, 0.0]])


def rk4(f: Callable[[Vec], Vec], x: Vec, dt: float) -> Vec:
    """One classical Runge-Kutta step of x_dot = f(x) over dt (inputs held by the caller)."""
    k1 = f(x)
    k2 = f(x + 0.5 * dt * k1)
    k3 = f(x + 0.5 * dt * k2)
    k4 = f(x + dt * k3)
    return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def expm(A: Mat) -> Mat:
    """Matrix exponential by scaling and squaring of the Taylor series (norm scaled under 1/2,
    20 terms: truncation below 1e-25 before squaring)."""
    norm = float(np.linalg.norm(A, 1))
    s = max(0, math.ceil(math.log2(norm / 0.5))) if norm > 0.5 else 0
    X = A / 2.0 ** s
    E = np.eye(A.shape[0])
    term = np.eye(A.shape[0])
    for k in range(1, 21):
        term = term @ X / k
        E = E + term
    for _ in range(s):
        E = E @ E
    return E


def as_vector(value: object, n: int, name: str) -> Vec:
    """Float vector of length n, finite, else ValueError naming `name`."""
    arr = np.asarray(value, dtype=float)
    if arr.shape == ():
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise ValueError(f'{name}: expected {n} values, got shape {arr.shape}')
    if not all_finite(arr):
        raise ValueError(f'{name}: values must be finite, got {arr.tolist()}')
    return arr


def as_matrix(value: object, shape: tuple[int, int], name: str, diagonal_ok: bool = True) -> Mat:
    """Float matrix of `shape` (a length-n list is read as a diagonal), finite, else ValueError."""
    arr = np.asarray(value, dtype=float)
    if diagonal_ok and arr.ndim == 1 and shape[0] == shape[1] and arr.shape == (shape[0],):
        arr = np.diag(arr)
    if arr.shape != shape:
        raise ValueError(f'{name}: expected shape {shape}, got {arr.shape}')
    if not np.all(np.isfinite(arr)):
        raise ValueError(f'{name}: values must be finite')
    return arr


def positive_definite(mat: Mat, name: str) -> Mat:
    """Return mat if it is symmetric positive definite, else ValueError naming it."""
    if not np.allclose(mat, mat.T, rtol=0.0, atol=1e-12):
        raise ValueError(f'{name}: must be symmetric, got {mat.tolist()}')
    if np.min(np.linalg.eigvalsh(mat)) <= 0.0:
        raise ValueError(f'{name}: must be positive definite, got {mat.tolist()}')
    return mat
