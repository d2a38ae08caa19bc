? [a, b]
: 1
{x: 1}: 2
urdf: &u x.urdf
qos_file: *u
