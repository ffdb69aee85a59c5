# Simulator of the 4 kg torpedo AUV of the seed paper (Table 2), flying the net-cage scenario.
# ROS 2 parameter file: `ros2 run auv_sim_node auv_sim_node --ros-args --params-file this`;
# the embedded runner reads the same file. Floats are written with a decimal point (ROS 2
# rejects an integer for a double parameter). Units: SI, radians, NED / FSD frames.
auv_sim_node:
  ros__parameters:
    dt: 0.01                      # [s] RK4 step and odometry period (seed: 0.01 s)
    real_time_factor: 1.0         # [-] ROS node only: 1.0 = real time, larger = faster
    actuator_time_constant: 0.0   # [s] first-order actuator lag, 0.0 = off
    command_delay_steps: 0        # [steps of dt] the command given at step k acts from k + N
    # Seed initial conditions: x = y = 0, z = 0.15 m, u = 0.01 m/s, everything else zero.
    initial_eta: [0.0, 0.0, 0.15, 0.0, 0.0]   # x, y, z [m], theta, psi [rad]
    initial_nu: [0.01, 0.0, 0.0, 0.0, 0.0]    # u, v, w [m/s], q, r [rad/s]
    publish_tf: true
    # ROS graph only: hold the clock at t = 0 until the rest of the stack is connected
    # (matched subscriptions and publishers), so that the trial and its bag start at trial
    # time 0; run_sil.sh and the SIL launch set the counts of the stack they start.
    start_after_subscribers: 0
    start_after_clock_subscribers: 0
    start_after_command_publishers: 0
    start_timeout: 0.0            # [s] wall clock: a gate still closed then is an error; 0: wait
    # ROS graph only: lockstep steps to t + dt once the command stamped t is in (run_sil.sh
    # and the SIL launch set it); false steps on the wall clock at real_time_factor.
    lockstep: false
    lockstep_timeout: 10.0        # [s] wall clock, lockstep only: a silent stack is an error
    publish_clock: true           # false: a stand-in vehicle driver (no /clock, ROS stamps)
    # ROS graph only: at shutdown the node logs the odometry-to-wrench latency (p50, p99) and
    # the steps that used a command computed for older odometry; run_sil.sh sets this file.
    timing_report: ''

    # Coefficients of seed eq. (3), derived from Table 2 by
    # `python3 -m auv_sim_node.hydrodynamics` (see src/auv_sim_node/doc/vehicle_parameters.md).
    # A test keeps these values equal to the derivation.
    vehicle:
      m11: 4.5135                 # [kg]
      m22: 7.1789                 # [kg]
      m33: 7.1789                 # [kg]
      m55: 0.050744               # [kg m^2]
      m66: 0.050744               # [kg m^2]
      d_u: 0.22567                # [kg/s]
      d_v: 19.872                 # [kg/s]
      d_w: 19.872                 # [kg/s]
      d_q: 0.57429                # [N m s]
      d_r: 0.57429                # [N m s]
      d_uu: 3.1786                # [kg/m]
      d_vv: 23.336                # [kg/m]
      d_ww: 57.383                # [kg/m]
      d_qq: 0.075618              # [N m s^2]
      d_rr: 0.030751              # [N m s^2]
      weight: 39.24               # [N]
      buoyancy: 39.2              # [N]
      restoring_moment: 0.3924    # [N m] z_G W - z_B B
      tau1_max: 13.166            # [N]
      tau2_max: 1.5619            # [N m]
      tau3_max: 1.5619            # [N m]

    # Seed eq. (23): each channel is sum_i A_i sin(omega_i t + phi_i); a cosine has
    # phi = pi/2 = 1.5707963267948966, pi/6 = 0.5235987755982988, pi/4 = 0.7853981633974483.
    disturbance:
      enabled: true
      onset: 100.0                # [s]
      surge:                      # [N]
        amplitudes: [1.5, 0.5]
        frequencies: [0.8, 1.5]
        phases: [0.5235987755982988, 1.5707963267948966]
      sway:                       # [N]
        amplitudes: [2.0, 0.8]
        frequencies: [0.6, 1.2]
        phases: [0.5235987755982988, 1.5707963267948966]
      heave:                      # [N]
        amplitudes: [2.5, 1.0]
        frequencies: [0.9, 2.0]
        phases: [0.0, 1.5707963267948966]
      pitch:                      # [N m]
        amplitudes: [0.5, 0.2]
        frequencies: [0.7, 1.8]
        phases: [0.7853981633974483, 1.5707963267948966]
      yaw:                        # [N m]
        amplitudes: [0.4, 0.3]
        frequencies: [0.5, 1.6]
        phases: [1.5707963267948966, 1.5707963267948966]

    sensor_noise:
      enabled: false
      seed: 0
      position_std: 0.0           # [m]
      attitude_std: 0.0           # [rad]
      linear_velocity_std: 0.0    # [m/s]
      angular_velocity_std: 0.0   # [rad/s]

    # Faults of the odometry link (all off): see auv_sim_node's doc/faults.md.
    faults:
      drop: 0.0                   # probability a state is not published [-]
      delay: 0.0                  # probability a state is published delay_steps late [-]
      delay_steps: 1              # [steps]
      duplicate: 0.0              # probability a state is published twice [-]
      seed: 0
      outage_start: 0.0           # [s]
      outage_duration: 0.0        # [s], 0: no outage
