# Dynamic controller (inner velocity loop) of the LARC stack: ARC with projection-based,
# rate-limited RLS (seed eqs. (9)-(14)), and the RC and PID baselines.
# ROS 2 parameter file: `ros2 run larc_dynamics_ctrl larc_controller --ros-args --params-file
# this`; the embedded runner reads the same file. Floats are written with a decimal point
# (ROS 2 rejects an integer for a double parameter). Units: SI, radians, FSD body frame.
# Channel order of every 3-vector: surge u, pitch rate q, yaw rate r.
# See src/larc_dynamics_ctrl/doc/controller.md for the design behind every number.
larc_controller:
  ros__parameters:
    controller_type: arc            # arc (ARC; LARC when guidance has a profile), rc or pid
    control_period: 0.01            # [s] odometry period, for the sampled-data gain check
    stale_timeout: 0.2              # [s] zero wrench when odometry or setpoint is older
    diagnostics_period: 1.0         # [s] /diagnostics at least this often, and on changes
    estimates_period: 0.1           # [s] parameter estimates; 0.0 = every control step

    # Known model: inertias incl. added mass, hydrostatics, actuator limits. The values of
    # the simulated vehicle (config/auv_sim.yaml); set them to the real vehicle's.
    vehicle:
      m11: 4.5135                   # [kg]
      m55: 0.050744                 # [kg m^2]
      m66: 0.050744                 # [kg m^2]
      weight: 39.24                 # [N]
      buoyancy: 39.2                # [N]
      restoring_moment: 0.3924      # [N m] z_G W - z_B B
      tau1_max: 13.166              # [N]
      tau2_max: 1.5619              # [N m]
      tau3_max: 1.5619              # [N m]

    # Estimated coefficients Theta of eq. (9): nominal value (RC's model, ARC's initial
    # estimate) = the Table 2 derivation of auv_sim_node; bounds a factor of two either way.
    model:
      c_u:                          # [kg] surge Coriolis coefficient of (v r - w q), m22 = m33
        nominal: 7.1789
        min: 3.5894
        max: 14.358
      d_u:                          # [kg/s] linear surge damping
        nominal: 0.22567
        min: 0.11284
        max: 0.45134
      d_uu:                         # [kg/m] quadratic surge damping
        nominal: 3.1786
        min: 1.5893
        max: 6.3572
      c_q:                          # [kg] pitch Munk coefficient of u w, m33 - m11
        nominal: 2.6654
        min: 1.3327
        max: 5.3308
      d_q:                          # [N m s] linear pitch damping
        nominal: 0.57429
        min: 0.28714
        max: 1.1486
      d_qq:                         # [N m s^2] quadratic pitch damping
        nominal: 0.075618
        min: 0.037809
        max: 0.15124
      c_r:                          # [kg] yaw Munk coefficient of -u v, m22 - m11
        nominal: 2.6654
        min: 1.3327
        max: 5.3308
      d_r:                          # [N m s] linear yaw damping
        nominal: 0.57429
        min: 0.28714
        max: 1.1486
      d_rr:                         # [N m s^2] quadratic yaw damping
        nominal: 0.030751
        min: 0.015376
        max: 0.061502

    # ARC and RC feedback, eqs. (13)-(14); seed Sec. 4: K_D, delta, gamma_p.
    robust:
      k_d: [2.5, 8.0, 7.5]          # [N s/m, N m s/rad, N m s/rad]
      delta: 0.05                   # [m/s, rad/s] boundary layer of the robust term
      gamma_p: 0.5                  # [N/m, N m/rad] adaptation gain of the bound estimate
      h_initial: [2.0, 0.025, 0.025]  # [N, N m, N m] ARC's h_hat(0)
      # [N, N m, N m] known bound h of eq. (14): RC's fixed bound, the cap of ARC's h_hat;
      # k_d + h_max / delta must stay below 2 m / control_period
      # (903, 10.1, 10.1): pitch and yaw have little room left by the seed's K_D.
      h_max: [8.0, 0.05, 0.05]

    # RLS of Sec. 3.2.1; seed Sec. 4: lambda, P(0) = 100 I, rate limit 10 per second.
    rls:
      forgetting_factor: 0.98       # per control step: a memory of 0.5 s at 100 Hz
      initial_covariance: 100.0
      rate_limit: 10.0              # [unit of each coefficient per s]
      filter_bandwidth: 10.0        # [rad/s] state-variable filter a / (s + a)
      max_trace: 300.0              # wind-up guard on trace(P) per channel, = trace(P(0))

    # PID baseline: SIMC PI rules with K_P = K_D (larc_dynamics_ctrl.tuning), T_d = 0.
    pid:
      kp: [2.5, 8.0, 7.5]           # [N s/m, N m s/rad, N m s/rad]
      ki: [4.894, 315.3, 277.1]     # [N/m, N m/rad, N m/rad]
      kd: [0.0, 0.0, 0.0]           # [N s^2/m, N m s^2/rad, N m s^2/rad]
      tracking_time_constant: [0.5108, 0.02537, 0.02706]  # [s] back-calculation T_t = T_i
      filter_bandwidth: 10.0        # [rad/s] derivative filter

    # Loop latency: the command acts command_delay_steps control steps late, through a
    # first-order actuator lag. ARC and RC predict the state their command will meet (their
    # model over the commands in flight); PID, without a model, has K_P lowered to keep
    # gain_margin at the latency (SIMC K_I). The simulator's latency is set apart (auv_sim.yaml);
    # run_sil.sh, campaign.sh and compare.sh tell the controllers the simulator's unless
    # --latency-unknown. On a vehicle, set the measured latency here. doc/controller.md, sec. 8.
    latency:
      command_delay_steps: 0        # [steps of control_period]
      actuator_time_constant: 0.0   # [s] 0.0 = no lag
      gain_margin: 1.5              # [-] PID only
