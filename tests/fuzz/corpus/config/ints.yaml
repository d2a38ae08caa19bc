urdf: ""
sensors:
  seed: 4294967296
  encoder: {std: -1}
command: {max_age_ticks: 2.5}
