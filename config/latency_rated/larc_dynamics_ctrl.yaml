# The dynamic controller of config/larc_dynamics_ctrl.yaml with its feedback gains rated for
# a loop latency: commands acting 2 control steps (20 ms) late through a 0.05 s actuator lag,
# with a gain margin of 1.5 in every loop (larc_dynamics_ctrl.tuning.latency_rated; the
# derivation and the measurements: src/larc_dynamics_ctrl/doc/controller.md, section 8).
# Everything but robust.k_d, h_initial, h_max and the PID gains is the shipped file's.
# Use it with `--config-dir config/latency_rated` (the simulator and guidance files are the
# shipped ones, linked). Channel order of every 3-vector: surge u, pitch rate q, yaw rate r.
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

    # ARC and RC feedback, eqs. (13)-(14): the seed's K_D, h_initial and h_max times
    # (0.913, 0.300, 0.320), so that K_D + h_max / delta is the latency's stability limit
    # (222.6, 4.055, 4.084) over 1.5; delta and gamma_p are the seed's.
    robust:
      k_d: [2.283, 2.403, 2.402]  # [N s/m, N m s/rad, N m s/rad]
      delta: 0.05                   # [m/s, rad/s] boundary layer of the robust term
      gamma_p: 0.5                  # [N/m, N m/rad] adaptation gain of the bound estimate
      h_initial: [1.826, 0.007509, 0.008007]  # [N, N m, N m] ARC's h_hat(0)
      # [N, N m, N m] known bound h of eq. (14): RC's fixed bound, the cap of ARC's h_hat
      h_max: [7.305, 0.01502, 0.01601]

    # RLS of Sec. 3.2.1; seed Sec. 4: lambda, P(0) = 100 I, rate limit 10 per second.
    rls:
      forgetting_factor: 0.98       # per control step: a memory of 0.5 s at 100 Hz
      initial_covariance: 100.0
      rate_limit: 10.0              # [unit of each coefficient per s]
      filter_bandwidth: 10.0        # [rad/s] state-variable filter a / (s + a)
      max_trace: 300.0              # wind-up guard on trace(P) per channel, = trace(P(0))

    # PID baseline: SIMC PI rules with K_P = min(seed K_D, PI stability limit (130.5, 2.188,
    # 2.188) / 1.5) (larc_dynamics_ctrl.tuning), T_d = 0.
    pid:
      kp: [2.5, 1.459, 1.459]  # [N s/m, N m s/rad, N m s/rad]
      ki: [4.894, 16.51, 16.75]  # [N/m, N m/rad, N m/rad]
      kd: [0.0, 0.0, 0.0]           # [N s^2/m, N m s^2/rad, N m s^2/rad]
      tracking_time_constant: [0.5108, 0.08836, 0.08706]  # [s] back-calculation T_t = T_i
      filter_bandwidth: 10.0        # [rad/s] derivative filter
