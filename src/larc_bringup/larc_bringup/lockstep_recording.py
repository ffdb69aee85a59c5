"""
The bag of a lockstep trial: each step's messages as the graph's nodes publish them.

Topics, message types, frames, stamps and offered QoS are the graph's, so nothing downstream
of a bag can tell which executor wrote it. The per-step topics go through the byte-exact
encoders of :mod:`larc_common.cdr`: building and serialising message objects would cost more
than the simulation (figures in ``doc/embedded.md``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

from larc_common import cdr, frames, topics
from larc_common import conversions as cv
from larc_common.stamps import NS_PER_S, stamp_ns, stamp_sec_nanosec
from larc_common.state import VehicleState, Wrench5
from larc_common.wire import OdometryWriter
from larc_dynamics_ctrl.controller import (
    ControllerStatus,
    ControlOutput,
    Decimator,
    DiagnosticThrottle,
    DynamicController,
)
from larc_dynamics_ctrl.messages import diagnostics_msg
from larc_guidance.ffc_los import GuidanceOutput
from larc_guidance.messages import path_msg, ReferenceFields, ReferenceWriter
from larc_guidance.trajectory import ReferenceSample, Trajectory
from larc_recording.bag import BagRecorder

RECORDED_TOPICS = topics.TRIAL_TOPICS
"""What the runner records, as ``ros2 bag record`` of the graph's topics would."""


class LockstepRecorder:
    """
    Writes a lockstep trial into a rosbag2, one :meth:`record_step` per control step.

    Creating it creates the bag and writes the static transforms and the route
    (``/tf_static``, ``auv/path``), as the simulator and the trajectory publisher do at
    start; ``custom_data`` goes into its ``metadata.yaml``. The parameter estimates and
    diagnostics follow the controller node's publication rules: decimated to
    ``estimates_period``; on every change and every ``diagnostics_period`` [s].

    Raises
    ------
    larc_common.files.OutputExistsError
        If the bag exists and ``overwrite`` is false.

    """

    def __init__(self, path: Path, *, storage: str, overwrite: bool, trajectory: Trajectory,
                 controller: DynamicController, estimates_period: float,
                 diagnostics_period: float,
                 noise_variances: tuple[tuple[float, ...], tuple[float, ...]],
                 compression: str = 'none', custom_data: Mapping[str, str] | None = None
                 ) -> None:
        self.bag = BagRecorder(path, RECORDED_TOPICS, storage=storage, overwrite=overwrite,
                               compression=compression, custom_data=custom_data)
        try:
            fsd, path_frame = topics.FRAME_BASE_LINK_FSD, topics.FRAME_PATH
            self._controller = controller
            self._clock = cdr.ClockEncoder()
            self._wrench = cdr.StampedVectorsEncoder(fsd, 6)
            self._twist = cdr.StampedVectorsEncoder(fsd, 6)
            self._path_vector = cdr.StampedVectorsEncoder(path_frame, 3)
            self._reference = ReferenceWriter()
            self._tf = cdr.TransformEncoder(topics.FRAME_ODOM, topics.FRAME_BASE_LINK)
            names = controller.estimate_names
            self._estimates = (cdr.Float64ArrayEncoder(','.join(names), len(names))
                               if names else None)
            self._estimates_gate = Decimator(estimates_period)
            self._diagnostics_gate = DiagnosticThrottle(diagnostics_period)
            pose_variance, twist_variance = noise_variances
            self._odometry = OdometryWriter(pose_variance, twist_variance)
            self.bag.write(topics.TF_STATIC, self.bag.types.TFMessage(
                transforms=cv.static_frame_transforms(self.bag.types)), 0)
            self.bag.write(topics.PATH, path_msg(self.bag.types, 0.0, trajectory, 1.0), 0)
        except BaseException:
            self.bag.abort()
            raise

    @property
    def message_count(self) -> int:
        """Messages written so far."""
        return self.bag.message_count

    def record_step(self, t: float, odometry: Sequence[VehicleState],
                    reference: ReferenceSample | ReferenceFields,
                    guidance: GuidanceOutput | None,
                    output: ControlOutput | None, disturbance: Wrench5,
                    controller: ControllerStatus | None = None) -> None:
        """
        Write the messages of the control step at ``t`` [s].

        ``odometry`` is what the simulator published at this step, in order (one state, or
        what the odometry faults released, each with its own stamp), ``reference`` the
        reference sample (or its message's fields), ``guidance`` and ``output`` the guidance
        and controller steps (None when the step's own odometry did not go out on time, so
        neither stepped),
        ``disturbance`` the applied ``tau_d`` [N, N m]; ``controller`` the controller's
        status after the step, if not the recorder's controller itself (a flight as one
        kernel: :mod:`larc_bringup.kernel_flight`).
        """
        write = self.bag.write_raw
        stamp = stamp_ns(t)
        # Every message of the step carries the stamp t: split it once (as
        # stamp_sec_nanosec(t) does), not once per message.
        sec, nanosec = divmod(stamp, NS_PER_S)
        write(topics.CLOCK, self._clock.encode_stamp(sec, nanosec), stamp)
        odometry_encoder = self._odometry
        poses = []
        for measured in odometry:
            x, y, z, theta, psi = measured.eta
            # The quaternion once, for the odometry and the TF of the same pose.
            orientation = frames.euler_zyx_to_quaternion(0.0, theta, psi)
            # With odometry faults a released state may be older than the step.
            t_pose = measured.t
            pose_sec, pose_nanosec = ((sec, nanosec) if t_pose == t
                                      else stamp_sec_nanosec(t_pose))
            write(topics.ODOMETRY, odometry_encoder.encode_pose(
                pose_sec, pose_nanosec, (x, y, z), orientation, measured.nu), stamp)
            poses.append((pose_sec, pose_nanosec, (x, y, z), orientation))
        du, dv, dw, dq, dr = disturbance
        wrench = self._wrench.encode_stamp
        write(topics.DISTURBANCE, wrench(sec, nanosec, du, dv, dw, 0.0, dq, dr), stamp)
        if output is not None:
            command = output.command
            write(topics.WRENCH_COMMAND, wrench(sec, nanosec, command.tau1, 0.0, 0.0, 0.0,
                                                command.tau2, command.tau3), stamp)
        write(topics.REFERENCE, self._reference.encode_fields_stamp(sec, nanosec, reference)
              if isinstance(reference, ReferenceFields)
              else self._reference.encode_stamp(sec, nanosec, reference), stamp)
        g = guidance
        if g is not None:
            twist = self._twist.encode_stamp
            path_vector = self._path_vector.encode_stamp
            write(topics.VELOCITY_SETPOINT,
                  twist(sec, nanosec, g.u_d, 0.0, 0.0, 0.0, g.q_d, g.r_d), stamp)
            write(topics.ACCELERATION_SETPOINT,
                  twist(sec, nanosec, g.du_d, 0.0, 0.0, 0.0, g.dq_d, g.dr_d), stamp)
            write(topics.FEEDFORWARD, path_vector(sec, nanosec, *g.feedforward), stamp)
            write(topics.PATH_ERROR, path_vector(sec, nanosec, *g.path_error), stamp)
            write(topics.ATTITUDE_ERROR, path_vector(sec, nanosec, 0.0, g.theta_e, g.psi_e),
                  stamp)
        for pose_sec, pose_nanosec, position_ned, orientation in poses:
            position, rotation = frames.pose_ned_fsd_to_enu_flu(position_ned, orientation)
            write(topics.TF, self._tf.encode_stamp(pose_sec, pose_nanosec, position, rotation),
                  stamp)
        if output is None:
            return
        if controller is None:
            controller = self._controller
        if self._estimates is not None and self._estimates_gate.due(t):
            write(topics.PARAMETER_ESTIMATES, self._estimates.encode(controller.estimates()),
                  stamp)
        if self._diagnostics_gate.due(t, output.level, output.message):
            self.bag.write(topics.DIAGNOSTICS, diagnostics_msg(
                self.bag.types, t, controller, output), stamp)

    def close(self) -> Path:
        """Finish the bag and return its directory."""
        return self.bag.close()

    def abort(self) -> None:
        """Remove the partial bag."""
        self.bag.abort()
