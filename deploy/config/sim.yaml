# stork-sim: the Simbody simulator core (sim/sim_config.h documents every field).
# Every value below is the default; units are SI (m, s, kg, N, rad). Unknown keys are errors.

urdf: ../../sim/models/stork_biped.urdf   # robot model, relative to this file
gravity: 9.81                             # [m/s^2], along -z
control_period: 0.001                     # one control tick [s]

integrator:
  method: symplectic_euler       # symplectic_euler (fixed step, guarded) | semi_explicit_euler2 | runge_kutta_merson | runge_kutta_3 | runge_kutta_feldberg | verlet
  accuracy: 1.0e-3               # relative accuracy of the error control (Simbody methods) [-]
  max_step: 5.0e-4               # largest internal step [s], <= control_period; symplectic_euler: the step
  fixed_step: false              # Simbody methods: true = every step is max_step, no error control

ground_contact:                  # sole spheres vs the ground half-space z <= 0
  stiffness: 2.0e6               # Hunt-Crossley/Hertz k in f = k d^1.5 (1 + 1.5 c d_dot) [N/m^1.5]
  dissipation: 1.0               # c [s/m]
  static_friction: 0.9           # mu_s [-]
  dynamic_friction: 0.8          # mu_d [-], <= mu_s
  viscous_friction: 0.0          # mu_v [s/m]
  friction: bristle              # bristle (elastic stick-slip, anchored springs) | regularised (Simbody's Stribeck law)
  tangential_stiffness_ratio: 0.6666666666666666  # bristle: k_t / k_n (Mindlin 2(1-nu)/(2-nu), rubber nu = 0.5) [-]
  tangential_dissipation: 5.0    # bristle: spring damping k_t c_t d (tau = c_t d ~ 3.5 ms: sway damping ratio ~0.2) [s/m]
  transition_velocity: 0.01      # bristle: sliding sticks again below this slip speed; regularised: slip speed of peak friction [m/s]
  sphere_radius: 0.01            # [m]; lowest point on the sole plane
  points_x: 3                    # spheres along the sole rim, corners included [-]
  points_y: 2                    # spheres across the sole, corners included [-]

joints:
  urdf_damping: true             # apply the URDF <dynamics damping> as viscous joint damping
  limit_stiffness: 2000.0        # joint-limit stop stiffness [N m/rad], 0 = no stops
  limit_dissipation: 1.0         # joint-limit stop dissipation [s/rad]

command:
  fallback_damping: 3.0          # joint damping when a tick has no valid command [N m s/rad]
  max_age_ticks: 0               # accepted command age in ticks; 0 = lockstep (current tick only)

stance:                          # settled double-support start
  knee: 0.4                      # knee bend [rad]; hip pitch = ankle pitch = -knee/2
  settle_time: 0.5               # settling under the PD hold before tick 0 [s]
  kp: 600.0                      # PD hold stiffness [N m/rad]
  kd: 6.0                        # PD hold damping [N m s/rad]

ball:                            # pendulum ball (disturbance)
  rod_length: 1.0                # pivot to ball centre [m]
  impact_height: 0.8             # struck point above the ground [m]
  default_radius: 0.1            # when a request gives 0 [m]
  default_drop_height: 0.3       # release height above the impact point, when a request gives 0 [m]
  stiffness: 2.0e6               # sphere-box Hunt-Crossley k [N/m^1.5]
  dissipation: 0.3               # sphere-box Hunt-Crossley c [s/m]

sensors:                         # Gaussian noise (std) and constant bias per component; on by
                                 # default (a small IMU/encoder/F-T set); all 0 gives ideal sensors
  seed: 1                        # std::mt19937 seed, re-applied at every reset
  encoder:         {std: 1.0e-4, bias: 0.0}   # [rad]
  joint_velocity:  {std: 0.02, bias: 0.0}     # [rad/s]
  imu_orientation: {std: 0.002, bias: 0.0}    # small rotation about each torso axis [rad]
  gyro:            {std: 0.005, bias: 0.002}  # [rad/s]
  accelerometer:   {std: 0.05, bias: 0.02}    # [m/s^2]
  foot_force:      {std: 2.0, bias: 0.0}      # [N]
  foot_torque:     {std: 0.2, bias: 0.0}      # [N m]

survival:
  liftoff_force: 5.0             # a foot below this normal force is unloaded [N]
  liftoff_time: 0.05             # unloaded this long starts the one-foot phase [s]
  touchdown_force: 20.0          # swing foot above this touched down [N]
  stance_tilt_limit: 0.15        # stance sole tilt [rad]
  stance_slip_limit: 0.02        # stance sole drift since lift-off [m]
  torso_tilt_limit: 1.0          # torso z vs world z [rad]; 0.5 failed runs that recovered (docs/simulator.md)
  body_contact_margin: 0.0       # a non-foot body touches the ground below this height [m]
  com_recovery_time: 3.0         # after a hit the CoM must be back within this [s]
  com_recovery_tolerance: 0.05   # horizontal distance to the pre-hit CoM [m]
