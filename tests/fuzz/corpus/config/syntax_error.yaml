urdf: robot.urdf
contact: {stiffness: [1, 2
