# Planar hopper metadata. q = (base_x, base_z, base_pitch, hip, leg): the body's
# centre of mass (x, z) in m, its pitch in rad, the leg angle in rad, the leg length in m.
name: hopper
contact_frames: [foot]
actuated_joints: [hip, leg]
trunk_frame: body
base_height_index: 1      # base_z
base_axes: [x, z, ry]     # a planar floating base
contact_axes: [x, z]      # the hopper moves in the x-z plane
nominal_joints: {hip: 0.0, leg: 0.5}
friction: 0.8
foot_radius: 0.0          # a point foot
pd_gains: {hip: [100.0, 5.0], leg: [2000.0, 50.0]}
