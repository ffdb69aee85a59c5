"""
Tests for larc_common.frames: NED/FSD <-> ENU/FLU conventions and quaternion helpers.

scipy's ``Rotation`` is the independent oracle: quaternions in the same scalar-last order
``(x, y, z, w)``, ZYX Euler angles as its intrinsic ``'ZYX'`` with ``[yaw, pitch, roll]``.
"""

import ast
import math
import pathlib

from larc_common import frames as fr
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

N_RANDOM = 300
MAX_PITCH = math.pi / 2.0 - 0.01
IDENTITY: fr.Quaternion = (0.0, 0.0, 0.0, 1.0)
ORIGIN: fr.Vector3 = (0.0, 0.0, 0.0)

# NED -> ENU axis permutation and FSD -> FLU axis flip, written down independently.
M_ENU_FROM_NED = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
M_FLU_FROM_FSD = np.diag([1.0, -1.0, -1.0])


# --------------------------------------------------------------------------------------------
# Independent reference helpers (scipy).
# --------------------------------------------------------------------------------------------


def euler_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Return the reference body-to-world matrix Rz(yaw) Ry(pitch) Rx(roll)."""
    result: np.ndarray = Rotation.from_euler('ZYX', [yaw, pitch, roll]).as_matrix()
    return result


def mat(q: fr.Quaternion) -> np.ndarray:
    """Return the rotation matrix of ``q`` (any non-zero norm)."""
    result: np.ndarray = Rotation.from_quat(q).as_matrix()
    return result


def rotate(q: fr.Quaternion, v: fr.Vector3) -> np.ndarray:
    """Return ``R(q) v``."""
    result: np.ndarray = Rotation.from_quat(q).apply(v)
    return result


def to_enu_flu(q_ned_fsd: fr.Quaternion) -> fr.Quaternion:
    """Return the attitude of base_link in odom of an attitude of FSD in NED."""
    return fr.pose_ned_fsd_to_enu_flu(ORIGIN, q_ned_fsd)[1]


def to_ned_fsd(q_enu_flu: fr.Quaternion) -> fr.Quaternion:
    """Return the attitude of FSD in NED of an attitude of base_link in odom."""
    return fr.pose_enu_flu_to_ned_fsd(ORIGIN, q_enu_flu)[1]


def random_quaternion(rng: np.random.Generator) -> fr.Quaternion:
    """Draw a uniformly distributed unit quaternion."""
    v = rng.normal(size=4)
    v /= np.linalg.norm(v)
    return (float(v[0]), float(v[1]), float(v[2]), float(v[3]))


def random_euler(rng: np.random.Generator) -> tuple[float, float, float]:
    """Draw (roll, pitch, yaw) with pitch away from the singularity."""
    roll = float(rng.uniform(-math.pi, math.pi))
    pitch = float(rng.uniform(-MAX_PITCH, MAX_PITCH))
    yaw = float(rng.uniform(-math.pi, math.pi))
    return roll, pitch, yaw


def random_vector(rng: np.random.Generator, scale: float = 10.0) -> fr.Vector3:
    """Draw a random 3-vector."""
    v = rng.uniform(-scale, scale, size=3)
    return (float(v[0]), float(v[1]), float(v[2]))


def angle_diff(a: float, b: float) -> float:
    """Smallest absolute difference between two angles in radians."""
    return abs(math.remainder(a - b, 2.0 * math.pi))


def assert_same_rotation(a: fr.Quaternion, b: fr.Quaternion, tol: float = 1e-9) -> None:
    """Assert two quaternions are equal up to sign (same rotation)."""
    dot = abs(sum(x * y for x, y in zip(a, b, strict=True)))
    assert dot == pytest.approx(1.0, abs=tol), (a, b)
    sign = 1.0 if sum(x * y for x, y in zip(a, b, strict=True)) >= 0.0 else -1.0
    assert np.allclose(np.array(a), sign * np.array(b), atol=math.sqrt(tol)), (a, b)


def assert_canonical_unit(q: fr.Quaternion) -> None:
    """Assert ``q`` is a unit quaternion with w >= 0."""
    assert len(q) == 4
    assert all(isinstance(c, float) for c in q)
    assert math.hypot(*q) == pytest.approx(1.0, abs=1e-12)
    assert q[3] >= 0.0


@pytest.fixture
def rng() -> np.random.Generator:
    """Seeded random generator so failures are reproducible."""
    return np.random.default_rng(20240611)


# --------------------------------------------------------------------------------------------
# Module hygiene.
# --------------------------------------------------------------------------------------------


def test_module_imports_only_stdlib_math() -> None:
    """
    frames.py must stay free of rclpy, message packages and numpy (hot path).

    ``larc_common.lanes`` gives its functions their math (``math`` on the hot path, NumPy
    only for arrays of lanes); ``larc_common.kernels`` marks them for the compiled kernels,
    and numba is imported only by the hook that runs once those are asked for.
    """
    assert fr.__file__ is not None
    tree = ast.parse(pathlib.Path(fr.__file__).read_text(encoding='utf-8'))
    hooks = [node for node in tree.body if isinstance(node, ast.FunctionDef)
             and any(ast.unparse(d) == 'kernels.when_compiled' for d in node.decorator_list)]
    in_hooks = {id(node) for hook in hooks for node in ast.walk(hook)}
    imported: set[str] = set()
    for node in ast.walk(tree):
        if id(node) in in_hooks:
            continue
        if isinstance(node, ast.Import):
            imported.update(alias.name.split('.')[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            assert node.module is not None
            if node.module == 'larc_common':
                imported.update(f'larc_common.{alias.name}' for alias in node.names)
            else:
                imported.add(node.module if node.module == 'larc_common.lanes'
                             else node.module.split('.')[0])
    assert imported <= {'math', 'typing', '__future__', 'larc_common.lanes',
                        'larc_common.kernels'}, imported
    hooked = {node.module for hook in hooks for node in ast.walk(hook)
              if isinstance(node, ast.ImportFrom)}
    assert hooked == {'numba.extending'}


# --------------------------------------------------------------------------------------------
# Euler angles.
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ('roll', 'pitch', 'yaw', 'expected'),
    [
        (0.0, 0.0, 0.0, (0.0, 0.0, 0.0, 1.0)),
        (math.pi / 2, 0.0, 0.0, (math.sqrt(0.5), 0.0, 0.0, math.sqrt(0.5))),
        (0.0, math.pi / 2, 0.0, (0.0, math.sqrt(0.5), 0.0, math.sqrt(0.5))),
        (0.0, 0.0, math.pi / 2, (0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5))),
        (0.0, 0.0, -math.pi / 2, (0.0, 0.0, -math.sqrt(0.5), math.sqrt(0.5))),
        (0.0, 0.0, math.pi, (0.0, 0.0, 1.0, 0.0)),
    ],
)
def test_euler_to_quaternion_known_values(
    roll: float, pitch: float, yaw: float, expected: fr.Quaternion
) -> None:
    """Single-axis rotations give the textbook quaternions in (x, y, z, w) order."""
    q = fr.euler_zyx_to_quaternion(roll, pitch, yaw)
    assert_canonical_unit(q)
    assert q == pytest.approx(expected, abs=1e-12)


def test_euler_quaternion_euler_round_trip(rng: np.random.Generator) -> None:
    """Euler -> quaternion -> Euler reproduces the angles away from gimbal lock."""
    for _ in range(N_RANDOM):
        roll, pitch, yaw = random_euler(rng)
        q = fr.euler_zyx_to_quaternion(roll, pitch, yaw)
        assert_canonical_unit(q)
        r2, p2, y2 = fr.quaternion_to_euler_zyx(q)
        assert r2 == pytest.approx(roll, abs=1e-9)
        assert p2 == pytest.approx(pitch, abs=1e-9)
        assert y2 == pytest.approx(yaw, abs=1e-9)


def test_quaternion_euler_quaternion_round_trip(rng: np.random.Generator) -> None:
    """Quaternion -> Euler -> quaternion gives the same rotation (up to sign)."""
    for _ in range(N_RANDOM):
        q = random_quaternion(rng)
        roll, pitch, yaw = fr.quaternion_to_euler_zyx(q)
        assert -math.pi < roll <= math.pi
        assert -math.pi / 2 <= pitch <= math.pi / 2
        assert -math.pi < yaw <= math.pi
        q2 = fr.euler_zyx_to_quaternion(roll, pitch, yaw)
        assert_same_rotation(q, q2)
        assert q2 == pytest.approx(fr.normalize_quaternion(q), abs=1e-9)


def test_quaternion_to_euler_accepts_non_unit_quaternion(rng: np.random.Generator) -> None:
    """A scaled (or negated) quaternion yields the same Euler angles."""
    for _ in range(20):
        roll, pitch, yaw = random_euler(rng)
        q = fr.euler_zyx_to_quaternion(roll, pitch, yaw)
        for scale in (3.7, -0.2):
            scaled = (q[0] * scale, q[1] * scale, q[2] * scale, q[3] * scale)
            assert fr.quaternion_to_euler_zyx(scaled) == pytest.approx(
                (roll, pitch, yaw), abs=1e-9
            )


def test_euler_output_range_prefers_plus_pi() -> None:
    """Yaw and roll of -pi are reported as +pi, the interval is (-pi, pi]."""
    _, _, yaw = fr.quaternion_to_euler_zyx(fr.euler_zyx_to_quaternion(0.0, 0.0, -math.pi))
    assert yaw == pytest.approx(math.pi, abs=1e-12)
    roll, _, _ = fr.quaternion_to_euler_zyx(fr.euler_zyx_to_quaternion(-math.pi, 0.0, 0.0))
    assert roll == pytest.approx(math.pi, abs=1e-12)
    assert fr.quaternion_to_euler_zyx((0.0, 0.0, 1.0, 0.0)) == (0.0, 0.0, math.pi)
    assert fr.quaternion_to_euler_zyx((0.0, 0.0, -1.0, 0.0)) == (0.0, 0.0, math.pi)


@pytest.mark.parametrize('sign', [1.0, -1.0])
def test_quaternion_to_euler_at_gimbal_lock(sign: float, rng: np.random.Generator) -> None:
    """At pitch = +-pi/2 the conversion does not raise and reproduces the rotation."""
    for _ in range(50):
        roll, _, yaw = random_euler(rng)
        q = fr.euler_zyx_to_quaternion(roll, sign * math.pi / 2, yaw)
        r2, p2, y2 = fr.quaternion_to_euler_zyx(q)
        assert p2 == pytest.approx(sign * math.pi / 2, abs=1e-12)
        # Convention: roll is 0 in gimbal lock, yaw carries yaw - roll (+pi/2) or
        # yaw + roll (-pi/2).
        assert r2 == 0.0
        assert angle_diff(y2, yaw - sign * roll) < 1e-9
        assert -math.pi < y2 <= math.pi
        np.testing.assert_allclose(euler_matrix(r2, p2, y2), mat(q), atol=1e-12)
        np.testing.assert_allclose(euler_matrix(r2, p2, y2), euler_matrix(roll, p2, yaw),
                                   atol=1e-12)


@pytest.mark.parametrize('delta', [1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12, 0.0])
@pytest.mark.parametrize('sign', [1.0, -1.0])
def test_quaternion_to_euler_near_gimbal_lock(
    delta: float, sign: float, rng: np.random.Generator
) -> None:
    """Close to the singularity the recovered angles still reproduce the rotation."""
    for _ in range(20):
        roll, _, yaw = random_euler(rng)
        pitch = sign * (math.pi / 2 - delta)
        q = fr.euler_zyx_to_quaternion(roll, pitch, yaw)
        r2, p2, y2 = fr.quaternion_to_euler_zyx(q)
        assert p2 == pytest.approx(pitch, abs=1e-12)
        np.testing.assert_allclose(euler_matrix(r2, p2, y2), euler_matrix(roll, pitch, yaw),
                                   atol=1e-9)
        if delta >= 1e-4:  # far enough from the pole for roll and yaw to be well defined
            assert r2 == pytest.approx(roll, abs=1e-9)
            assert y2 == pytest.approx(yaw, abs=1e-9)


def test_quaternion_to_euler_clamps_asin_argument() -> None:
    """Rounding that pushes sin(pitch) above 1 must not raise a math domain error."""
    s = math.sqrt(0.5)
    assert 2.0 * (s * s) > 1.0  # the raw asin argument really is out of range here
    for q in [(0.0, s, 0.0, s), (0.0, -s, 0.0, s), (0.0, 1.0000001 * s, 0.0, s)]:
        roll, pitch, yaw = fr.quaternion_to_euler_zyx(q)
        assert math.isfinite(roll) and math.isfinite(yaw)
        assert abs(pitch) == pytest.approx(math.pi / 2, abs=1e-6)
        np.testing.assert_allclose(euler_matrix(roll, pitch, yaw), mat(q), atol=1e-12)


# --------------------------------------------------------------------------------------------
# Euler angles against the oracle.
# --------------------------------------------------------------------------------------------


def test_oracle_is_the_zyx_product_of_elementary_rotations() -> None:
    """The oracle's intrinsic 'ZYX' is Rz(yaw) Ry(pitch) Rx(roll); extrinsic 'zyx' is not."""
    roll, pitch, yaw = 0.3, -0.4, 1.1
    c, s = math.cos(roll), math.sin(roll)
    rx = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
    c, s = math.cos(pitch), math.sin(pitch)
    ry = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    c, s = math.cos(yaw), math.sin(yaw)
    rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    np.testing.assert_allclose(euler_matrix(roll, pitch, yaw), rz @ ry @ rx, atol=1e-15)
    extrinsic = Rotation.from_euler('zyx', [yaw, pitch, roll]).as_matrix()
    assert not np.allclose(extrinsic, rz @ ry @ rx)


def test_euler_to_quaternion_matches_the_oracle(rng: np.random.Generator) -> None:
    """euler_zyx_to_quaternion(r, p, y) is scipy's quaternion of Rz(y) Ry(p) Rx(r), w >= 0."""
    for _ in range(N_RANDOM):
        roll, pitch, yaw = random_euler(rng)
        q = fr.euler_zyx_to_quaternion(roll, pitch, yaw)
        assert_canonical_unit(q)
        expected = Rotation.from_euler('ZYX', [yaw, pitch, roll]).as_quat()
        np.testing.assert_allclose(q, expected * math.copysign(1.0, expected[3]), atol=1e-15)
        np.testing.assert_allclose(mat(q), euler_matrix(roll, pitch, yaw), atol=1e-12)


def test_quaternion_to_euler_matches_the_oracle(rng: np.random.Generator) -> None:
    """Away from gimbal lock the angles are scipy's, for any unit quaternion."""
    for _ in range(N_RANDOM):
        q = random_quaternion(rng)
        yaw, pitch, roll = Rotation.from_quat(q).as_euler('ZYX')
        if abs(pitch) > MAX_PITCH:
            continue
        got = fr.quaternion_to_euler_zyx(q)
        assert got[1] == pytest.approx(pitch, abs=1e-9)
        assert angle_diff(got[0], roll) < 1e-9 and angle_diff(got[2], yaw) < 1e-9


def test_positive_ned_angles_have_marine_meaning() -> None:
    """In NED/FSD: yaw > 0 turns north -> east, pitch > 0 is nose-up, roll > 0 starboard down."""
    a = 0.3
    nose = rotate(fr.euler_zyx_to_quaternion(0.0, 0.0, a), (1.0, 0.0, 0.0))
    assert tuple(nose) == pytest.approx((math.cos(a), math.sin(a), 0.0), abs=1e-12)  # east
    nose = rotate(fr.euler_zyx_to_quaternion(0.0, a, 0.0), (1.0, 0.0, 0.0))
    assert tuple(nose) == pytest.approx((math.cos(a), 0.0, -math.sin(a)), abs=1e-12)  # up
    starboard = rotate(fr.euler_zyx_to_quaternion(a, 0.0, 0.0), (0.0, 1.0, 0.0))
    assert tuple(starboard) == pytest.approx((0.0, math.cos(a), math.sin(a)), abs=1e-12)


# --------------------------------------------------------------------------------------------
# Normalization and canonical sign.
# --------------------------------------------------------------------------------------------


def test_normalize_quaternion_scales_and_canonicalizes() -> None:
    """Normalization gives unit length and w >= 0, keeping the rotation."""
    q = fr.normalize_quaternion((0.0, 0.0, -3.0, -4.0))
    assert q == pytest.approx((0.0, 0.0, 0.6, 0.8), abs=1e-15)
    assert fr.normalize_quaternion((0.0, 0.0, 3.0, 4.0)) == pytest.approx(q, abs=1e-15)
    assert fr.normalize_quaternion((0.0, 0.0, 0.0, -2.0)) == (0.0, 0.0, 0.0, 1.0)
    # w == 0: q and -q are both rotations by pi, they must map to one representative.
    assert fr.normalize_quaternion((0.0, -2.0, 0.0, 0.0)) == (0.0, 1.0, 0.0, 0.0)
    assert fr.normalize_quaternion((-1.0, 1.0, 0.0, 0.0)) == fr.normalize_quaternion(
        (1.0, -1.0, 0.0, 0.0)
    )
    # Huge and tiny but valid norms do not overflow or underflow.
    assert fr.normalize_quaternion((0.0, 0.0, 0.0, 1e200)) == (0.0, 0.0, 0.0, 1.0)
    assert fr.normalize_quaternion((1e-9, 0.0, 0.0, 0.0)) == pytest.approx(
        (1.0, 0.0, 0.0, 0.0), abs=1e-15
    )


def test_normalize_quaternion_random(rng: np.random.Generator) -> None:
    """Random scalings and sign flips normalize to the same canonical quaternion."""
    for _ in range(100):
        q = random_quaternion(rng)
        scale = float(rng.uniform(0.01, 100.0)) * float(rng.choice([-1.0, 1.0]))
        n = fr.normalize_quaternion((q[0] * scale, q[1] * scale, q[2] * scale, q[3] * scale))
        assert_canonical_unit(n)
        expected = np.array(q) * (1.0 if q[3] >= 0.0 else -1.0)
        np.testing.assert_allclose(n, expected, atol=1e-12)


@pytest.mark.parametrize(
    'bad',
    [
        (0.0, 0.0, 0.0, 0.0),
        (math.nan, 0.0, 0.0, 1.0),
        (0.0, 0.0, 0.0, math.nan),
        (math.inf, 0.0, 0.0, 1.0),
        (0.0, -math.inf, 0.0, 0.0),
    ],
)
def test_normalize_quaternion_rejects_degenerate(bad: fr.Quaternion) -> None:
    """Zero and non-finite quaternions raise a ValueError naming the problem."""
    with pytest.raises(ValueError, match='quaternion'):
        fr.normalize_quaternion(bad)


def test_zero_quaternion_message_mentions_norm() -> None:
    """The error message distinguishes a zero norm from non-finite components."""
    with pytest.raises(ValueError, match='norm'):
        fr.normalize_quaternion((0.0, 0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match='finite'):
        fr.normalize_quaternion((math.nan, math.nan, math.nan, math.nan))


def test_functions_reject_degenerate_quaternions() -> None:
    """Functions that consume quaternions propagate the ValueError."""
    zero: fr.Quaternion = (0.0, 0.0, 0.0, 0.0)
    nan_q: fr.Quaternion = (math.nan, 0.0, 0.0, 1.0)
    for bad in (zero, nan_q):
        with pytest.raises(ValueError):
            fr.quaternion_to_euler_zyx(bad)
        with pytest.raises(ValueError):
            fr.pose_ned_fsd_to_enu_flu(ORIGIN, bad)
        with pytest.raises(ValueError):
            fr.pose_enu_flu_to_ned_fsd(ORIGIN, bad)


# --------------------------------------------------------------------------------------------
# Axis conventions.
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ('ned', 'enu'),
    [
        ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),  # north
        ((0.0, 1.0, 0.0), (1.0, 0.0, 0.0)),  # east
        ((0.0, 0.0, 1.0), (0.0, 0.0, -1.0)),  # down
        ((1.0, 2.0, 3.0), (2.0, 1.0, -3.0)),
    ],
)
def test_ned_enu_basis(ned: fr.Vector3, enu: fr.Vector3) -> None:
    """North, east and down map to ENU y, x and -z."""
    assert fr.pose_ned_fsd_to_enu_flu(ned, IDENTITY)[0] == enu
    assert fr.pose_enu_flu_to_ned_fsd(enu, IDENTITY)[0] == ned


@pytest.mark.parametrize(
    ('fsd', 'flu'),
    [
        ((1.0, 0.0, 0.0), (1.0, 0.0, 0.0)),  # forward
        ((0.0, 1.0, 0.0), (0.0, -1.0, 0.0)),  # starboard = -left
        ((0.0, 0.0, 1.0), (0.0, 0.0, -1.0)),  # down = -up
        ((1.0, 2.0, 3.0), (1.0, -2.0, -3.0)),
    ],
)
def test_fsd_flu_basis(fsd: fr.Vector3, flu: fr.Vector3) -> None:
    """Forward stays, starboard becomes -left, down becomes -up."""
    assert fr.twist_flu_to_fsd(flu, flu) == (fsd, fsd)


def test_axis_maps_round_trip(rng: np.random.Generator) -> None:
    """The axis maps are involutions and agree with the independent matrices."""
    for _ in range(100):
        v = random_vector(rng)
        enu = fr.pose_ned_fsd_to_enu_flu(v, IDENTITY)[0]
        assert fr.pose_enu_flu_to_ned_fsd(enu, IDENTITY)[0] == v
        assert fr.twist_flu_to_fsd(*fr.twist_flu_to_fsd(v, v)) == (v, v)
        np.testing.assert_allclose(enu, M_ENU_FROM_NED @ np.array(v), atol=0.0)
        np.testing.assert_allclose(fr.twist_flu_to_fsd(v, v)[0], M_FLU_FROM_FSD @ np.array(v),
                                   atol=0.0)


def test_static_transform_constants(rng: np.random.Generator) -> None:
    """The constants are the stated quaternions and rotate like the axis maps."""
    s = math.sqrt(0.5)
    assert fr.Q_ENU_FROM_NED == pytest.approx((s, s, 0.0, 0.0), abs=1e-15)
    assert fr.Q_FLU_FROM_FSD == (1.0, 0.0, 0.0, 0.0)
    np.testing.assert_allclose(mat(fr.Q_ENU_FROM_NED), M_ENU_FROM_NED, atol=1e-15)
    np.testing.assert_allclose(mat(fr.Q_FLU_FROM_FSD), M_FLU_FROM_FSD, atol=1e-15)
    for _ in range(50):
        v = random_vector(rng)
        np.testing.assert_allclose(rotate(fr.Q_ENU_FROM_NED, v), M_ENU_FROM_NED @ np.array(v),
                                   atol=1e-12)
        np.testing.assert_allclose(rotate(fr.Q_FLU_FROM_FSD, v), M_FLU_FROM_FSD @ np.array(v),
                                   atol=1e-12)


# --------------------------------------------------------------------------------------------
# Attitude and pose conversion NED/FSD <-> ENU/FLU.
# --------------------------------------------------------------------------------------------

# (roll, pitch, yaw) in NED/FSD -> expected (roll, pitch, yaw) in ENU/FLU.
KNOWN_ATTITUDES = [
    pytest.param((0.0, 0.0, 0.0), (0.0, 0.0, math.pi / 2), id='north'),
    pytest.param((0.0, 0.0, math.pi / 2), (0.0, 0.0, 0.0), id='east'),
    pytest.param((0.0, 0.0, math.pi), (0.0, 0.0, -math.pi / 2), id='south'),
    pytest.param((0.0, 0.0, -math.pi / 2), (0.0, 0.0, math.pi), id='west'),
    pytest.param((0.0, 0.0, math.pi / 4), (0.0, 0.0, math.pi / 4), id='north-east'),
    pytest.param((0.0, 0.0, -3 * math.pi / 4), (0.0, 0.0, -3 * math.pi / 4), id='south-west'),
    pytest.param((0.0, 0.0, -math.pi / 4), (0.0, 0.0, 3 * math.pi / 4), id='north-west'),
    pytest.param((0.0, 0.3, 0.0), (0.0, -0.3, math.pi / 2), id='north-nose-up'),
    pytest.param((0.0, -0.5, math.pi / 2), (0.0, 0.5, 0.0), id='east-nose-down'),
    pytest.param((0.2, 0.0, 0.0), (0.2, 0.0, math.pi / 2), id='north-starboard-down'),
    pytest.param((0.1, 0.25, 1.0), (0.1, -0.25, math.pi / 2 - 1.0), id='combined'),
    pytest.param((-2.0, -1.2, -2.5), (-2.0, 1.2, math.pi / 2 + 2.5 - 2 * math.pi),
                 id='combined-wrapped'),
]


def assert_same_physical_attitude(q_ned_fsd: fr.Quaternion, q_enu_flu: fr.Quaternion) -> None:
    """Both attitudes point the body's forward, starboard and down axes the same way."""
    forward_ned = rotate(q_ned_fsd, (1.0, 0.0, 0.0))
    starboard_ned = rotate(q_ned_fsd, (0.0, 1.0, 0.0))
    down_ned = rotate(q_ned_fsd, (0.0, 0.0, 1.0))
    forward_enu = rotate(q_enu_flu, (1.0, 0.0, 0.0))
    left_enu = rotate(q_enu_flu, (0.0, 1.0, 0.0))
    up_enu = rotate(q_enu_flu, (0.0, 0.0, 1.0))
    np.testing.assert_allclose(M_ENU_FROM_NED @ forward_ned, forward_enu, atol=1e-12)
    np.testing.assert_allclose(M_ENU_FROM_NED @ starboard_ned, -left_enu, atol=1e-12)
    np.testing.assert_allclose(M_ENU_FROM_NED @ down_ned, -up_enu, atol=1e-12)


@pytest.mark.parametrize(('ned_euler', 'enu_euler'), KNOWN_ATTITUDES)
def test_known_attitudes(
    ned_euler: tuple[float, float, float], enu_euler: tuple[float, float, float]
) -> None:
    """Known headings and tilts convert to the expected REP-103 Euler angles."""
    roll, pitch, yaw = ned_euler
    q_ned = fr.euler_zyx_to_quaternion(roll, pitch, yaw)
    q_enu = to_enu_flu(q_ned)
    assert_canonical_unit(q_enu)

    # The expected ENU angles follow the rule yaw_enu = pi/2 - yaw_ned, pitch flips sign.
    assert enu_euler[0] == pytest.approx(roll, abs=1e-15)
    assert enu_euler[1] == pytest.approx(-pitch, abs=1e-15)
    assert angle_diff(enu_euler[2], math.pi / 2 - yaw) < 1e-12
    assert -math.pi < enu_euler[2] <= math.pi

    got = fr.quaternion_to_euler_zyx(q_enu)
    assert got[0] == pytest.approx(enu_euler[0], abs=1e-12)
    assert got[1] == pytest.approx(enu_euler[1], abs=1e-12)
    assert got[2] == pytest.approx(enu_euler[2], abs=1e-12)
    assert_same_rotation(q_enu, fr.euler_zyx_to_quaternion(*enu_euler))
    assert_same_physical_attitude(q_ned, q_enu)

    # The nose direction in ENU computed by hand: (cos p sin y, cos p cos y, sin p).
    expected_nose = (math.cos(pitch) * math.sin(yaw), math.cos(pitch) * math.cos(yaw),
                     math.sin(pitch))
    np.testing.assert_allclose(rotate(q_enu, (1.0, 0.0, 0.0)), expected_nose, atol=1e-12)

    # And back.
    assert_same_rotation(to_ned_fsd(q_enu), q_ned)


def test_known_quaternions() -> None:
    """Exact quaternions for the level, north-heading case in both directions."""
    s = math.sqrt(0.5)
    # Level and heading north: base_link is yawed by +pi/2 in odom.
    assert to_enu_flu(IDENTITY) == pytest.approx((0.0, 0.0, s, s), abs=1e-15)
    # base_link level facing east (identity in odom) is FSD yawed by +pi/2 in NED.
    assert to_ned_fsd(IDENTITY) == pytest.approx((0.0, 0.0, s, s), abs=1e-15)


def test_orientation_conversion_matches_matrices(rng: np.random.Generator) -> None:
    """R_enu_flu == M_enu_ned @ R_ned_fsd @ M_fsd_flu and the general Euler rule holds."""
    for _ in range(N_RANDOM):
        roll, pitch, yaw = random_euler(rng)
        q_ned = fr.euler_zyx_to_quaternion(roll, pitch, yaw)
        q_enu = to_enu_flu(q_ned)
        assert_canonical_unit(q_enu)
        expected = M_ENU_FROM_NED @ euler_matrix(roll, pitch, yaw) @ M_FLU_FROM_FSD.T
        np.testing.assert_allclose(mat(q_enu), expected, atol=1e-12)
        r2, p2, y2 = fr.quaternion_to_euler_zyx(q_enu)
        assert r2 == pytest.approx(roll, abs=1e-9)
        assert p2 == pytest.approx(-pitch, abs=1e-9)
        assert angle_diff(y2, math.pi / 2 - yaw) < 1e-9
        assert_same_physical_attitude(q_ned, q_enu)


def test_orientation_round_trip(rng: np.random.Generator) -> None:
    """NED/FSD -> ENU/FLU -> NED/FSD is the identity on canonical quaternions."""
    for _ in range(N_RANDOM):
        q = random_quaternion(rng)
        back = to_ned_fsd(to_enu_flu(q))
        assert_canonical_unit(back)
        assert_same_rotation(back, q)
        forth = to_enu_flu(to_ned_fsd(q))
        assert_same_rotation(forth, q)


def test_orientation_conversions_are_involutions(rng: np.random.Generator) -> None:
    """Both static rotations are half turns, so each conversion equals its inverse."""
    for _ in range(50):
        q = random_quaternion(rng)
        a = to_enu_flu(q)
        assert_same_rotation(a, to_ned_fsd(q))
        assert_same_rotation(to_enu_flu(a), q)
        # ... but it is not the identity map.
        assert abs(sum(x * y for x, y in zip(a, q, strict=True))) < 1.0 - 1e-6


def test_pose_round_trip(rng: np.random.Generator) -> None:
    """Full pose round trip on random poses, positions included."""
    for _ in range(N_RANDOM):
        position = random_vector(rng, scale=100.0)
        q = random_quaternion(rng)
        p_enu, q_enu = fr.pose_ned_fsd_to_enu_flu(position, q)
        assert p_enu == (position[1], position[0], -position[2])
        assert q_enu == to_enu_flu(q)
        p_ned, q_ned = fr.pose_enu_flu_to_ned_fsd(p_enu, q_enu)
        assert p_ned == pytest.approx(position, abs=1e-12)
        assert_same_rotation(q_ned, q)
        # A point fixed on the hull lands at the same physical place in both worlds.
        offset_fsd = random_vector(rng, scale=2.0)
        point_ned = np.array(position) + rotate(q, offset_fsd)
        point_enu = np.array(p_enu) + rotate(q_enu, tuple(M_FLU_FROM_FSD @ offset_fsd))
        np.testing.assert_allclose(M_ENU_FROM_NED @ point_ned, point_enu, atol=1e-10)


def test_known_pose() -> None:
    """Vehicle 10 m north, 5 m east, 3 m deep, heading east, level."""
    p_enu, q_enu = fr.pose_ned_fsd_to_enu_flu((10.0, 5.0, 3.0),
                                              fr.euler_zyx_to_quaternion(0.0, 0.0, math.pi / 2))
    assert p_enu == (5.0, 10.0, -3.0)
    assert q_enu == pytest.approx(IDENTITY, abs=1e-15)


# --------------------------------------------------------------------------------------------
# Twists.
# --------------------------------------------------------------------------------------------


def test_twist_known_signs() -> None:
    """Surge/roll rate keep their sign; sway, heave, pitch and yaw rates flip."""
    u, v, w = 1.5, 0.2, 0.1  # forward, to starboard, downward (m/s)
    p, q, r = 0.05, 0.1, 0.3  # roll, pitch (nose-up), yaw (to starboard) rates (rad/s)
    # Turning to starboard is a negative (clockwise) FLU yaw rate.
    linear_flu, angular_flu = (u, -v, -w), (p, -q, -r)
    assert fr.twist_flu_to_fsd(linear_flu, angular_flu) == ((u, v, w), (p, q, r))


def test_twist_round_trip_and_world_consistency(rng: np.random.Generator) -> None:
    """Twists round trip, and the world-frame velocities agree after NED -> ENU."""
    for _ in range(N_RANDOM):
        lin_flu = random_vector(rng, scale=2.0)
        ang_flu = random_vector(rng, scale=1.0)
        linear, angular = fr.twist_flu_to_fsd(lin_flu, ang_flu)
        assert fr.twist_flu_to_fsd(linear, angular) == (lin_flu, ang_flu)
        q_ned = random_quaternion(rng)
        q_enu = to_enu_flu(q_ned)
        np.testing.assert_allclose(M_ENU_FROM_NED @ rotate(q_ned, linear),
                                   rotate(q_enu, lin_flu), atol=1e-10)
        np.testing.assert_allclose(M_ENU_FROM_NED @ rotate(q_ned, angular),
                                   rotate(q_enu, ang_flu), atol=1e-10)


def test_yaw_rate_changes_heading_consistently() -> None:
    """Integrating r > 0 for a short time increases NED yaw and decreases ENU yaw."""
    r, dt = 0.4, 0.01
    q_ned = fr.euler_zyx_to_quaternion(0.0, 0.0, 0.5)
    angular_flu = (0.0, 0.0, -r)
    assert fr.twist_flu_to_fsd((0.0, 0.0, 0.0), angular_flu)[1] == (0.0, 0.0, r)
    # Body-frame angular velocity: R(t + dt) = R(t) exp(omega dt).
    q_ned_next = tuple((Rotation.from_quat(q_ned)
                        * Rotation.from_rotvec([0.0, 0.0, r * dt])).as_quat())
    q_enu_next = tuple((Rotation.from_quat(to_enu_flu(q_ned))
                        * Rotation.from_rotvec(np.array(angular_flu) * dt)).as_quat())
    assert fr.quaternion_to_euler_zyx(q_ned_next)[2] == pytest.approx(0.5 + r * dt, abs=1e-12)
    assert fr.quaternion_to_euler_zyx(q_enu_next)[2] == pytest.approx(
        math.pi / 2 - 0.5 - r * dt, abs=1e-12
    )
    assert_same_rotation(to_enu_flu(q_ned_next), q_enu_next)


# --------------------------------------------------------------------------------------------
# Angle wrapping.
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ('angle', 'expected'),
    [
        (0.0, 0.0),
        (math.pi, math.pi),
        (-math.pi, math.pi),
        (3 * math.pi, math.pi),
        (-3 * math.pi, math.pi),
        (5 * math.pi, math.pi),
        (2 * math.pi, 0.0),
        (-2 * math.pi, 0.0),
        (math.pi / 2, math.pi / 2),
        (-math.pi / 2, -math.pi / 2),
        (3 * math.pi / 2, -math.pi / 2),
        (-3 * math.pi / 2, math.pi / 2),
        (math.pi + 1e-9, -math.pi + 1e-9),
        (-math.pi + 1e-9, -math.pi + 1e-9),
        (math.pi - 1e-9, math.pi - 1e-9),
    ],
)
def test_wrap_to_pi_edge_cases(angle: float, expected: float) -> None:
    """Boundary values land in (-pi, pi] with +pi as the representative of +-pi."""
    result = fr.wrap_to_pi(angle)
    assert isinstance(result, float)
    assert -math.pi < result <= math.pi
    assert result == pytest.approx(expected, abs=1e-12)


@pytest.mark.parametrize('angle', [1e3, -1e3, 123456.789, -98765.4321, 1e6 + 0.25, 1e9])
def test_wrap_to_pi_large_values(angle: float) -> None:
    """Large angles wrap to an equivalent angle inside (-pi, pi]."""
    result = fr.wrap_to_pi(angle)
    assert -math.pi < result <= math.pi
    turns = (angle - result) / (2.0 * math.pi)
    assert turns == pytest.approx(round(turns), abs=1e-9)
    tol = 1e-15 * abs(angle) + 1e-12
    assert math.sin(result) == pytest.approx(math.sin(angle), abs=tol * 10)
    assert math.cos(result) == pytest.approx(math.cos(angle), abs=tol * 10)


def test_wrap_to_pi_random(rng: np.random.Generator) -> None:
    """Random angles keep sine and cosine and are idempotent under wrapping."""
    for angle in rng.uniform(-50.0, 50.0, size=N_RANDOM):
        a = float(angle)
        result = fr.wrap_to_pi(a)
        assert -math.pi < result <= math.pi
        assert math.sin(result) == pytest.approx(math.sin(a), abs=1e-12)
        assert math.cos(result) == pytest.approx(math.cos(a), abs=1e-12)
        assert fr.wrap_to_pi(result) == result
        if -math.pi < a <= math.pi:
            assert result == a


def test_wrap_to_pi_non_finite() -> None:
    """Non-finite input gives NaN instead of raising."""
    assert math.isnan(fr.wrap_to_pi(math.nan))
    assert math.isnan(fr.wrap_to_pi(math.inf))
    assert math.isnan(fr.wrap_to_pi(-math.inf))
