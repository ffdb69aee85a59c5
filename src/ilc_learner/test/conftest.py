"""Bags built in tmp_path with the rosbags Writer, for the learner's tests."""

from pathlib import Path

from larc_common import conversions as cv
from larc_common import topics
from larc_common.kinematics import frame_from_ned_rows
from larc_common.state import VehicleState
from larc_guidance.messages import reference_msg
from larc_guidance.trajectory import NetCageSpiral
from larc_recording.bag import BagRecorder
import numpy as np
import pytest

SHORT = NetCageSpiral(spiral_duration=10.0, helix_duration=20.0, spiral_turn_rate=0.3,
                      depth_span=2.0)
TRIAL_TOPICS = [topics.CLOCK, topics.ODOMETRY, topics.REFERENCE, topics.FEEDFORWARD]


def guidance_config(path: Path, trajectory: NetCageSpiral = SHORT) -> Path:
    """Write a guidance parameter file for ``trajectory``."""
    lines = ['/**:', '  ros__parameters:', '    trajectory:', '      kind: net_cage_spiral']
    for name in ('cage_radius', 'spiral_duration', 'spiral_turn_rate', 'helix_duration',
                 'helix_turn_rate', 'start_depth', 'depth_span'):
        lines.append(f'      {name}: {float(getattr(trajectory, name))!r}')
    path.write_text('\n'.join(lines) + '\n')
    return path


OUTSIDE_OFFSET = (0.2, -0.3, 0.4)
"""Serret-Frenet offset [m] of the odometry a bag holds outside the trial."""


def write_trial_bag(path: Path, *, offset=(0.0, 0.1, -0.05), trajectory=SHORT,
                    storage: str = 'mcap', until: float | None = None,
                    gap: tuple[float, float] | None = None, feedforward=None,
                    skip_topics=(), dt: float = 0.01, start: float = 0.0,
                    before: float = 0.0, after: float = 0.0,
                    references_until: float | None = None,
                    reference_gap: tuple[float, float] | None = None,
                    held_start: int = 0, namespace: str = '', nan_at: float | None = None,
                    frame_id: str = topics.FRAME_ODOM_NED) -> Path:
    """
    Record a trial whose vehicle sits at a fixed Serret-Frenet offset from the path.

    ``offset`` may be a function of t. ``feedforward`` (a function of t) is recorded as the
    applied eta_ILC. Trial time 0 is ROS time ``start`` [s]. As the ROS graph's recorder
    does, the bag may hold odometry without references ``before`` trial time 0 and ``after``
    the end [s], the vehicle then at :data:`OUTSIDE_OFFSET` from the route's ends; the
    references may stop at ``references_until`` while the odometry goes on to the end, or
    miss inside ``reference_gap`` (trial time [s]); and ``held_start`` copies of odometry
    stamped at trial time 0 (at :data:`OUTSIDE_OFFSET`) may precede the trial, as from a
    simulator holding its clock until the stack is up. The topics may be recorded under a
    ``namespace``, the odometry at trial time ``nan_at`` [s] may hold a NaN position, and
    the odometry may claim another ``frame_id``.
    """
    end = trajectory.duration if until is None else until
    last_reference = end if references_until is None else references_until

    with BagRecorder(path, TRIAL_TOPICS, storage=storage, namespace=namespace) as bag:

        def odometry(t: float, e) -> object:
            sample = trajectory.sample(min(max(t, 0.0), trajectory.duration))
            rows = np.array(frame_from_ned_rows(sample.theta_d, sample.psi_d))
            position = np.array(sample.position) + rows.T @ np.array(e)
            msg = cv.odometry_msg(bag.types, VehicleState(
                t=start + t, eta=(*position, sample.theta_d + 0.01, sample.psi_d - 0.02),
                nu=(sample.speed, 0.0, 0.0, 0.0, 0.0)))
            msg.header.frame_id = frame_id
            if nan_at is not None and abs(t - nan_at) < dt / 2.0:
                msg.pose.pose.position.x = float('nan')
            return msg

        for _ in range(held_start):
            bag.write(topics.ODOMETRY, odometry(0.0, OUTSIDE_OFFSET), round(start * 1e9))
        for k in range(-round(before / dt), round((end + after) / dt) + 1):
            t = k * dt
            if gap is not None and gap[0] < t < gap[1]:
                continue
            stamp = round((start + t) * 1e9)
            inside = 0.0 <= t <= end + 1e-9
            bag.write(topics.CLOCK, cv.clock_msg(bag.types, start + t), stamp)
            referenced = inside and t <= last_reference + 1e-9 and not (
                reference_gap is not None and reference_gap[0] < t < reference_gap[1])
            if referenced and 'reference' not in skip_topics:
                bag.write(topics.REFERENCE, reference_msg(bag.types, start + t,
                                                          trajectory.sample(t)), stamp)
            if 'odometry' not in skip_topics:
                e = (offset(t) if callable(offset) else offset) if inside else OUTSIDE_OFFSET
                bag.write(topics.ODOMETRY, odometry(t, e), stamp)
            if referenced and feedforward is not None:
                bag.write(topics.FEEDFORWARD, cv.vector3_msg(
                    bag.types, start + t, topics.FRAME_PATH, tuple(feedforward(t))), stamp)
    return path


@pytest.fixture
def config_file(tmp_path: Path) -> Path:
    """Return the guidance configuration of the short test route."""
    return guidance_config(tmp_path / 'guidance.yaml')


@pytest.fixture
def bags():
    """Return the bag and configuration builders of this module."""
    from types import SimpleNamespace

    return SimpleNamespace(write=write_trial_bag, config=guidance_config, route=SHORT)
