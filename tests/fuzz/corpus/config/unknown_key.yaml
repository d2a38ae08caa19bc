urdf: robot.urdf
ground_contact:
  stifness: 3
