urdf: robot.urdf
tpmpc:
  horizon: 1e999
  hip_offset: [1, 2]
  weights: [1]
stance_foot: middle
