# HyL metadata (paper era). The slider coordinate is the trunk-frame height.
name: hyl
contact_frames: [foot]
actuated_joints: [hfe, kfe]
trunk_frame: trunk
base_height_index: 0
base_axes: [z]          # the rail takes horizontal forces and all moments
contact_axes: [x, z]    # the leg swings in the x-z plane
nominal_joints: {hfe: 0.6, kfe: -1.5}
friction: 0.8           # HyQ simulation value
foot_radius: 0.02185    # contact is at the sphere centre, as in the paper
pd_gains: {hfe: [300.0, 10.0], kfe: [200.0, 6.0]}
