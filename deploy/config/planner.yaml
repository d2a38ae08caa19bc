# stork-planner (services/planner, docs/planner.md). Every field is optional; absent fields keep
# the defaults shown here. Units: m, s, kg. Equation numbers are the paper's (../shared/seed/).

urdf: ../../sim/models/stork_biped.urdf  # robot model, relative to this file
stand_config: wbc.yaml   # the WBC config (relative to this file): the stance foot and the CoM
                         # target come from its stand/contact sections (stand_reference.h), the
                         # one place they are set; stance_foot, reference.com_height and
                         # reference.sole_centre_in_foot are then not allowed here
control_period: 0.001    # time between two RobotStates [s] (1 kHz)
model_from_urdf: true    # take m_b, m_st, m_sw and l_x, l_y, l_z from the URDF (overrides tpmpc.*)
use_com_offset: true     # add (measured CoM - three-particle CoM) to D of (9), per tick

tpmpc:
  horizon: 20            # n, prediction steps [-] (1..64)
  dt: 0.02               # prediction step [s]; n * dt = 0.4 s covers a hit's 0.2-0.4 s recovery
  torso_mass: 22.0       # m_b [kg] (URDF torso)
  stance_leg_mass: 11.5  # m_st [kg] (URDF leg)
  swing_leg_mass: 11.5   # m_sw [kg]
  hip_offset: [-0.02, 0.06, 0.23]  # (l_x, l_y, l_z): hip = p_b + (l_x, +-l_y, -l_z) [m], (4)-(5)
  leg_length_max: 0.95   # L_leg: |hip - p_sw|_1 <= L_leg, (16) as 8 rows per step, hip turned with the torso [m]
  max_qp_iterations: 0   # active-set changes per solve, 0 = the solver's default [-]
  warm_start: true       # start each solve from the previous active set
  weights:               # diagonal weights of (10), per axis x, y, z
    Q: [2000.0, 2000.0, 500.0]        # CoM position [1/m^2]
    T: [50.0, 50.0, 10.0]             # CoM velocity, reference 0 [s^2/m^2]
    S_position: [20.0, 20.0, 20.0]    # swing foot position [1/m^2]
    S_velocity: [1.0, 1.0, 1.0]       # swing foot velocity [s^2/m^2]
    W_position: [200.0, 200.0, 200.0] # torso CoM position [1/m^2]
    W_velocity: [10.0, 10.0, 10.0]    # torso CoM velocity [s^2/m^2]
    R_torso: [0.1, 0.1, 0.1]          # torso acceleration input [s^4/m^2], > 0
    R_swing: [0.01, 0.01, 0.01]       # swing foot acceleration input [s^4/m^2], > 0

reference:               # hold references and phases (hold_reference.h)
  swing_reference: capture            # capture: swing foot where the hold starts; offset: below
  swing_offset: [0.0, 0.20, 0.10]     # offset mode: from the stance foot frame, x fwd, y to the swing side, z up [m]
  min_lift_height: 0.03               # swing foot frame above the stance foot frame before the hold [m]
  settle_speed: 0.05                  # the swing foot counts as settled below this speed [m/s]
  settle_time: 0.1                    # ... for this long, then the hold (and the TP-MPC) starts [s]
  touchdown_time: 0.02                # a swing-foot contact this long ends the hold [s]
