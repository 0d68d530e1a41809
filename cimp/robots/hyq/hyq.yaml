# HyQ metadata. The URDF and the standing pose (SRDF group state "standing") come from
# example-robot-data 6.0.0; this file adds what a planner needs on top.
name: hyq
root_joint: free_flyer     # q = [x, y, z, qx, qy, qz, qw, 12 joints]
contact_frames: [lf_foot, rf_foot, lh_foot, rh_foot]
actuated_joints: [lf_haa_joint, lf_hfe_joint, lf_kfe_joint,
                  rf_haa_joint, rf_hfe_joint, rf_kfe_joint,
                  lh_haa_joint, lh_hfe_joint, lh_kfe_joint,
                  rh_haa_joint, rh_hfe_joint, rh_kfe_joint]
trunk_frame: trunk
base_height_index: 2       # z of the base position
base_axes: [x, y, z, rx, ry, rz]
contact_axes: [x, y, z]
friction: 0.8              # HyQ simulation value
foot_radius: 0.02175       # URDF foot sphere; the contact point is its centre
pd_gains:
  lf_haa_joint: [300.0, 10.0]
  lf_hfe_joint: [300.0, 10.0]
  lf_kfe_joint: [200.0, 6.0]
  rf_haa_joint: [300.0, 10.0]
  rf_hfe_joint: [300.0, 10.0]
  rf_kfe_joint: [200.0, 6.0]
  lh_haa_joint: [300.0, 10.0]
  lh_hfe_joint: [300.0, 10.0]
  lh_kfe_joint: [200.0, 6.0]
  rh_haa_joint: [300.0, 10.0]
  rh_hfe_joint: [300.0, 10.0]
  rh_kfe_joint: [200.0, 6.0]
# trunk feedback of `cimp simulate` (Kp, Kd in 1/s^2, 1/s for the base position, then for its
# orientation): the free-flying trunk has no motor; see cimp/sim/simulate.py
trunk_gains: [100.0, 20.0, 100.0, 20.0]
