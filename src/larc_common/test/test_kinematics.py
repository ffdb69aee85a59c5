"""Zero-roll ZYX kinematics against scipy's rotations and finite differences of them."""

import ast
import math
import pathlib

from larc_common import kinematics as kin
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

RNG = np.random.default_rng(11)
# (theta, psi) away from the pitch singularity, with both signs and every quadrant of yaw.
ANGLES = [(float(a), float(b)) for a, b in zip(RNG.uniform(-1.4, 1.4, 40),
                                               RNG.uniform(-math.pi, math.pi, 40), strict=True)]


def rotation(theta: float, psi: float) -> Rotation:
    """Return Rz(psi) Ry(theta): intrinsic Z-Y'-X'' (yaw, pitch, roll = 0) in scipy."""
    return Rotation.from_euler('ZYX', [psi, theta, 0.0])


def test_module_imports_only_math_and_frames() -> None:
    """
    The kinematics stay plain ``math`` on floats; ``larc_common.lanes`` holds the rest.

    ``from larc_common import kernels`` marks ``eta_rate`` for the compiled kernels; that
    module imports numba only when they are asked for.
    """
    assert kin.__file__ is not None
    tree = ast.parse(pathlib.Path(kin.__file__).read_text(encoding='utf-8'))
    imported = {alias.name for node in ast.walk(tree) if isinstance(node, ast.Import)
                for alias in node.names}
    imported |= {node.module for node in ast.walk(tree)
                 if isinstance(node, ast.ImportFrom) and node.module is not None}
    assert imported <= {'math', '__future__', 'typing', 'larc_common', 'larc_common.frames',
                        'larc_common.lanes', 'larc_common.state'}, imported
    assert {alias.name for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)
            and node.module == 'larc_common' for alias in node.names} == {'kernels'}


@pytest.mark.parametrize(('theta', 'psi'), ANGLES)
def test_rotations_match_scipy(theta: float, psi: float) -> None:
    r = rotation(theta, psi)
    nu = RNG.normal(size=5)
    eta_dot = kin.eta_rate(math.cos(theta), math.sin(theta), math.cos(psi), math.sin(psi),
                           *nu)
    np.testing.assert_allclose(eta_dot[:3], r.apply(nu[:3]), atol=1e-14)
    assert eta_dot[3:] == (nu[3], nu[4] / math.cos(theta))
    rows = np.array(kin.frame_from_ned_rows(theta, psi))
    np.testing.assert_allclose(rows, r.as_matrix().T, atol=1e-15)


def test_positive_angles_have_marine_meaning() -> None:
    a = 0.3
    nose_up = kin.eta_rate(math.cos(a), math.sin(a), 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0)
    assert nose_up[:3] == pytest.approx((math.cos(a), 0.0, -math.sin(a)), abs=1e-15)  # up
    to_east = kin.eta_rate(1.0, 0.0, math.cos(a), math.sin(a), 1.0, 0.0, 0.0, 0.0, 0.0)
    assert to_east[:3] == pytest.approx((math.cos(a), math.sin(a), 0.0), abs=1e-15)


def _oracle_omega(theta_of, psi_of, t: float, h: float = 1e-5) -> np.ndarray:
    """World-frame angular velocity from the rotation vector of R(t + h) R(t - h)^T."""
    step = rotation(theta_of(t + h), psi_of(t + h)) * rotation(theta_of(t - h),
                                                               psi_of(t - h)).inv()
    omega: np.ndarray = step.as_rotvec() / (2.0 * h)
    return omega


@pytest.mark.parametrize(('theta', 'psi'), ANGLES[:15])
def test_angular_rates_are_the_derivative_of_the_rotation(theta: float, psi: float) -> None:
    theta_rate, psi_rate, theta_accel, psi_accel = RNG.uniform(-0.5, 0.5, 4)

    def theta_of(t: float) -> float:
        return theta + theta_rate * t + 0.5 * theta_accel * t * t

    def psi_of(t: float) -> float:
        return psi + psi_rate * t + 0.5 * psi_accel * t * t

    omega, omega_rate = kin.angular_rates_in_ned(psi, theta_rate, psi_rate, theta_accel,
                                                 psi_accel)
    np.testing.assert_allclose(omega, _oracle_omega(theta_of, psi_of, 0.0), atol=1e-9)
    h = 1e-3
    derivative = (_oracle_omega(theta_of, psi_of, h) - _oracle_omega(theta_of, psi_of, -h)) / (
        2.0 * h)
    np.testing.assert_allclose(omega_rate, derivative, atol=1e-6)
    in_frame = kin.angular_velocity_in_frame(theta, theta_rate, psi_rate)
    np.testing.assert_allclose(in_frame, rotation(theta, psi).inv().apply(omega), atol=1e-15)
    assert kin.euler_rates_from_ned(psi, omega, omega_rate) == pytest.approx(
        (theta_rate, psi_rate, theta_accel, psi_accel), abs=1e-15)


def test_frame_rates_invert_eq_1_attitude_rows() -> None:
    theta, q, r = 0.4, 0.05, -0.2
    _, _, _, theta_rate, psi_rate = kin.eta_rate(math.cos(theta), math.sin(theta), 1.0, 0.0,
                                                 0.0, 0.0, 0.0, q, r)
    _, q_out, r_out = kin.angular_velocity_in_frame(theta, theta_rate, psi_rate)
    assert (q_out, r_out) == pytest.approx((q, r), rel=1e-15)
