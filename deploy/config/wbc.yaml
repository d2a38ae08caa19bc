# stork-wbc: the whole-body controller and its stand planner (services/wbc/wbc_config.h documents
# every field). Values below are the defaults unless marked "tuned"; units SI (m, s, kg, N, rad).
# Unknown keys are errors.

urdf: ../../sim/models/stork_biped.urdf   # robot model, relative to this file
scheme: tpmpc                  # tpmpc | wbc-only (stork-wbc --scheme overrides)
control_period: 0.001          # one tick [s]
plan_lookahead: 0.0            # time into the SwingPlan sampled as the swing reference [s]
damping_compensation: true     # add the URDF joint damping times qd to the torques
qp_regularisation: 1.0e-8       # Tikhonov weight per level, relative; keeps each level PD (see wbc_config.h) [-]

gains:                         # task PD gains, per W axis x, y, z
  com_kp: [30.0, 30.0, 100.0]        # tuned (default [60, 60, 100]): (66) K_p,0 [1/s^2]
  com_kd: [10.0, 10.0, 20.0]         # tuned (default [16, 16, 20]): (66) K_d,0 [1/s]
  torso_kp: [150.0, 150.0, 100.0]    # (69) K_p,1 [1/s^2]
  torso_kd: [25.0, 25.0, 20.0]       # (69) K_d,1 [1/s]
  swing_kp: [400.0, 400.0, 400.0]    # tuned (default 150): (72) K_p,2 position [1/s^2]
  swing_kd: [40.0, 40.0, 40.0]       # tuned (default 25): (72) K_d,2 position [1/s]
  swing_rot_kp: [100.0, 100.0, 100.0]  # (72) K_p,2 orientation [1/s^2]
  swing_rot_kd: [20.0, 20.0, 20.0]     # (72) K_d,2 orientation [1/s]
  posture_kp: 30.0             # joint-posture regulariser (level 3) [1/s^2]
  posture_kd: 8.0              # [1/s]
  contact_kd: 10.0             # contact-row velocity damping (level 1) [1/s]

weights:                       # diagonal Q_i of (62) inside a level [-]
  com: 10.0                    # level 2, CoM (66)-(68)
  torso: 1.0                   # level 2, torso orientation (69)-(71)
  swing_position: 1.0          # level 3, swing foot position (72)-(75)
  swing_orientation: 0.3       # level 3, swing foot orientation
  wrench: 0.003                # level 3, contact wrench (76)-(77) [per N]
  posture: 0.5                 # tuned (default 0.05): level 3, joint posture
  hold_swing_posture: 0.05     # tuned (default: = posture): level 3, hold, joint posture of the swing leg only; 0.5 pulled the leg back to its hold posture and cancelled most of the TP-MPC swing plan (docs/wbc.md "Ball limits, session 5")

contact:
  sole_length: 0.22            # along x of the foot frame [m]
  sole_width: 0.10             # along y [m]
  sole_centre_x: 0.02          # sole centre ahead of the ankle axis [m]
  sole_depth: 0.05             # d of (84): ankle axis above the sole [m]
  zmp_margin: 0.01             # ZMP kept this far inside the sole edges [m]
  friction: 0.6                # mu of (89)-(93) [-] (ground: 0.8 dynamic, 0.9 static)
  min_normal_force: 5.0        # lower bound of a loaded foot's normal force [N]
  torque_limit_scale: 0.98     # torques within this fraction of the URDF effort limits [-]
  joint_limit_margin: 0.05     # level 2: joints kept this far inside the URDF position limits [rad]
  knee_min: 0.15               # knees kept bent at least this much (straight-leg singularity) [rad]
  limit_horizon: 0.25          # tuned (default 0.08): braking horizon of the joint-limit rows; 0.08 braked the swing hip pitch so hard at its limit after a hit that level 2 became infeasible and the stance foot yawed (docs/wbc.md) [s]
  edge_cop_whole_sole: true    # shift: the rolling swing foot's CoP anywhere in its sole (false: on the inner edge line)

stand:                         # double support -> shift -> lift -> hold (targets for hips at y = +-0.06 m: docs/wbc.md)
  stance_foot: left            # left | right
  settle_time: 0.3             # double support before the shift [s]
  shift_time: 1.5              # tuned (default 1.6): CoM shift, swing foot rolling on its inner edge [s]
  lift_time: 1.2               # tuned (default 0.8): swing foot lift; the CoM and torso blend to the hold over it [s]
  lift_fraction: 1.0           # tuned (default 0.45): the lift starts at this fraction of the shift [-]
  lift_height_fraction: 0.5    # the swing height rises over this fraction of the lift [-]
  lift_horizontal_start: 0.25  # the swing foot's horizontal motion starts at this fraction of the lift [-]
  lift_com_start: 0.5          # tuned (default 0): the CoM/torso blend to the hold starts here in the lift, so the swing leg lifts forward before the lateral CoM task crosses it (else it crosses behind) [-]
  shift_min_stance_force: 60.0 # stance foot normal force lower bound while the swing foot touches [N]
  com_offset: [0.0, 0.0, 0.60]   # tuned (default [0, 0.02, 0.58]): CoM target from the stance sole centre: x fwd, y to the swing side, z height [m]
  torso_rpy: [0.21, -0.02, 0.0]  # tuned (default [0.25, 0, 0]): hold torso target: roll and yaw towards the stance side, pitch fwd [rad]
  shift_torso_rpy: [0.28, -0.02, 0.0]  # tuned: torso target at the end of the shift (the lateral CoM follows the roll) [rad]
  shift_com_lateral_weight: 0.001  # tuned (default 1): lateral CoM row weight before the lift [-]
  swing_lift: [0.20, 0.25, 0.13]   # tuned: swing foot hold from its lift-off point: x fwd, y to the stance side, z up [m]
  swing_rpy: [-0.12, 0.0, 0.66]    # tuned: swing foot orientation after the lift: roll, yaw towards the stance side, pitch [rad]
  swing_posture: [0.68, 0.29, -1.19, 0.81, 0.26]  # tuned (default [0, 0, -0.5, 1, -0.5]): swing leg posture target: hip yaw, roll (to the stance side), pitch, knee, ankle [rad]
  resume_min_clearance: 0.02   # resume (a restarted stork-wbc): on one foot if the swing sole's lowest corner is this far above the stance sole [m]
  resume_blend_time: 1.0       # resume on one foot: CoM, torso and swing posture blend from the current pose to the hold targets over this [s]

safe:
  damping: 3.0                 # safe-mode joint damping [N m s/rad]
