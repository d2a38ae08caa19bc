urdf: robot.urdf
gravity: -3
control_period: .nan
integrator:
  max_step: .inf
