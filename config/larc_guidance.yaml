# Trajectory publisher and FFC-LOS guidance for the seed's net-cage inspection route.
# ROS 2 parameter file (floats with a decimal point); the embedded runner reads it too.
# Units: SI, radians, NED.
/**:
  ros__parameters:
    # Seed eqs. (21)-(22): bottom spiral to R over T1 at omega1 = 0.04 pi, then a helix
    # on the wall at omega2 = 2 pi / 45 descending depth_span over T2. Another cage (say
    # 15 m radius, 30 m deep) is an edit here; every profile records the route's identity.
    trajectory:
      kind: net_cage_spiral          # or: waypoints (a CSV t,x,y,z in s and m NED)
      cage_radius: 9.7               # [m]
      spiral_duration: 150.0         # [s]
      spiral_turn_rate: 0.12566370614359174   # [rad/s] = 0.04 pi
      helix_duration: 450.0          # [s]
      helix_turn_rate: 0.13962634015954636    # [rad/s] = 2 pi / 45
      start_depth: 0.15              # [m]
      depth_span: 19.55              # [m]
      waypoints_file: ''
      smoothing: 0.0                 # [s^3] 0.0 interpolates the waypoints

trajectory_publisher:
  ros__parameters:
    rate: 100.0                      # [Hz] the control rate
    path_resolution: 1.0             # [s] between poses of auv/path
    trial_start: -1.0                # [s] ROS time of trial time 0; negative: first tick
    start_after_subscribers: 0       # first tick with this many auv/reference subscribers
    exit_when_complete: false        # the SIL launch sets true to end with the route
    exit_after_readers: false        # the SIL launch sets true in lockstep

ffc_los_guidance:
  ros__parameters:
    gains:
      k_x: 0.6                       # seed K_p = diag(0.6, 0.6, 1.0)
      k_y: 0.6
      k_z: 1.0
      k_theta: 5.0                   # [1/s] the seed gives none; see GuidanceGains
      k_psi: 5.0                     # [1/s]
      lookahead_y: 2.0               # [m] Delta_y
      lookahead_z: 2.0               # [m] Delta_z
      u_min: 0.0                     # [m/s]
      u_max: 2.0                     # [m/s]
      q_max: 0.5                     # [rad/s]
      r_max: 0.5                     # [rad/s]
      min_course_speed: 0.2          # [m/s]
      filter_frequency: 30.0         # [rad/s]
    profile: ''                      # ILC feedforward profile; empty: none (ARC)
    max_reference_age: 0.2           # [s]
