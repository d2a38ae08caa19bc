# stork-estimator (services/estimator, docs/estimator.md). Every field is optional except urdf;
# absent fields keep the defaults shown here. Units: m, s, N, Hz.

urdf: ../../sim/models/stork_biped.urdf  # robot model, relative to this file
qos_file: ""                             # DDS QoS profiles; "" = the default lookup (common/dds)

contact:                 # contact from the F/T normal force (z of the foot frame), with hysteresis
  on_force: 40.0         # enter contact above this normal force [N] (robot weight ~441 N)
  off_force: 20.0        # leave contact below this normal force [N], < on_force

kalman:                  # linear KF over [p_WT, v_WT, p_sole_left, p_sole_right] in W
  acceleration_process: 0.1    # base acceleration model error, white-noise density [m/s^2/sqrt(Hz)]
  position_process: 0.001      # extra base-position random walk [m/sqrt(s)]
  stance_foot_process: 0.001   # random walk of a sole in contact [m/sqrt(s)]
  swing_foot_process: 10.0     # random walk of a sole not in contact (it is free) [m/sqrt(s)]
  foot_position_noise: 0.002   # std of p_sole - p_base = R_WT fk(q), per axis [m]
  foot_velocity_noise: 0.03    # std of v_base = -(w x r + R_WT J qd) from a stance sole, per axis [m/s]
  foot_height_noise: 0.001     # std of the height of a sole in contact [m]
  initial_position_std: 0.005  # base position at initialisation [m]
  initial_velocity_std: 0.05   # base velocity at initialisation [m/s]
  initial_foot_std: 0.005      # sole positions at initialisation [m]

geometry:
  sole_point: [0.02, 0.0, -0.05]  # point of each foot held fixed in contact, in the foot frame F [m]
  ground_height: 0.0              # height of that point in W when in contact [m]
  sole_length: 0.22               # sole extent along F's x, centred on sole_point [m]
  sole_width: 0.10                # sole extent along F's y [m]
  velocity_at_cop: true           # no-slip velocity at the foot point under the centre of pressure
                                  # (F/T wrench, clamped to the sole; still while the foot rolls
                                  # over an edge); false: at sole_point

joints:                    # optional first-order low-pass of the encoder signals
  position_cutoff_hz: 0.0  # [Hz], 0 = pass through
  velocity_cutoff_hz: 0.0  # [Hz], 0 = pass through

init_xy_origin: base           # first sample puts this at x = y = 0: base (as stork-sim starts) | feet_midpoint
nominal_period: 0.001          # dt when sample stamps are unusable [s]
max_period: 0.05               # stamp gaps <= 0 or above this use nominal_period [s]
quaternion_tolerance: 1.0e-6   # largest | |q| - 1 | of an accepted IMU quaternion [-]
