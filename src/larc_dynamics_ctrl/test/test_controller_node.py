"""The rclpy node around the core, with its publishers intercepted (ROS 2 only)."""

from pathlib import Path

from larc_common import conversions as cv
from larc_common.state import VehicleState
import pytest

CONFIG = Path(__file__).resolve().parents[3] / 'config' / 'larc_dynamics_ctrl.yaml'
REASON = 'the node needs rclpy and the ROS 2 Jazzy message packages; run on a Jazzy machine'


def test_node_steps_once_all_inputs_of_a_stamp_are_in_and_publishes_everything() -> None:
    rclpy = pytest.importorskip('rclpy', reason=REASON)
    pytest.importorskip('diagnostic_msgs.msg', reason=REASON)
    from larc_dynamics_ctrl.controller_node import ControllerNode
    from rclpy.serialization import deserialize_message, serialize_message

    rclpy.init(args=['--ros-args', '--params-file', str(CONFIG)])
    node = None
    try:
        node = ControllerNode()
        # Its publishers keep the contract's publisher history (readers keep 10).
        assert node._wrench_pub.qos_profile.depth == 1000
        sent: dict[str, list] = {}
        types = cv.message_types_from_rclpy()

        def intercept(out: list):
            def publish(msg) -> None:
                # The command goes out serialised (larc_common.wire): read it as rclpy would.
                out.append(deserialize_message(msg, types.WrenchStamped)
                           if isinstance(msg, bytes) else msg)
            return publish

        for name in ('_wrench_pub', '_estimates_pub', '_diagnostics_pub'):
            getattr(node, name).publish = intercept(sent.setdefault(name, []))
        # Setpoints before their odometry (DDS does not order topics): the step waits for it.
        node._on_velocity_setpoint(serialize_message(cv.velocity_setpoint_msg(
            types, 1.0, 1.5, 0.0, 0.1)))
        node._on_acceleration_setpoint(serialize_message(cv.acceleration_setpoint_msg(
            types, 1.0, 0.0, 0.0, 0.0)))
        node._on_odometry(serialize_message(cv.odometry_msg(types, VehicleState(
            t=1.0, eta=(0.0, 0.0, 5.0, 0.0, 0.0), nu=(1.35, 0.0, 0.0, 0.0, 0.1)))))
        (wrench,) = sent['_wrench_pub']
        assert wrench.header.frame_id == 'base_link_fsd'
        assert cv.seconds(wrench.header.stamp) == pytest.approx(1.0)
        assert wrench.wrench.force.x > 0.0
        (diagnostics,) = sent['_diagnostics_pub']
        assert diagnostics.status[0].level == types.DiagnosticStatus.OK
        (estimates,) = sent['_estimates_pub']
        assert estimates.layout.dim[0].label.startswith('c_u,d_u,d_uu')
        # The node's clock (system time here) is far past the odometry stamp: the watchdog
        # commands a zero wrench and reports it.
        node._on_watchdog()
        assert len(sent['_wrench_pub']) == 2
        assert sent['_wrench_pub'][-1].wrench.force.x == 0.0
        assert sent['_diagnostics_pub'][-1].status[0].level == types.DiagnosticStatus.ERROR
        # A wall-clock stamp (a vehicle without sim time): matched and copied to the
        # nanosecond, in the order guidance publishes.
        stamp = types.Time(sec=1_765_620_000, nanosec=123_456_789)
        odometry = cv.odometry_msg(types, VehicleState(
            t=2.0, eta=(0.0, 0.0, 5.0, 0.0, 0.0), nu=(1.35, 0.0, 0.0, 0.0, 0.1)))
        odometry.header.stamp = stamp
        acceleration = cv.acceleration_setpoint_msg(types, 2.0, 0.0, 0.0, 0.0)
        acceleration.header.stamp = stamp
        velocity = cv.velocity_setpoint_msg(types, 2.0, 1.5, 0.0, 0.1)
        velocity.header.stamp = stamp
        node._on_odometry(serialize_message(odometry))
        node._on_acceleration_setpoint(serialize_message(acceleration))
        assert len(sent['_wrench_pub']) == 2
        node._on_velocity_setpoint(serialize_message(velocity))
        assert len(sent['_wrench_pub']) == 3
        last = sent['_wrench_pub'][-1].header.stamp
        assert (last.sec, last.nanosec) == (stamp.sec, stamp.nanosec)
        # Time goes back (a restarted simulator): the controller resets and the odometry is
        # taken, not counted among the ignored ones.
        ignored = node._gate.ignored_odometry
        node._on_odometry(serialize_message(cv.odometry_msg(types, VehicleState(
            t=0.5, eta=(0.0, 0.0, 5.0, 0.0, 0.0), nu=(1.35, 0.0, 0.0, 0.0, 0.1)))))
        assert node._controller.resets == 1
        assert node._gate.odometry_ns == 500_000_000
        assert node._gate.ignored_odometry == ignored
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
