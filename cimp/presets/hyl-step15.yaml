description: HyL step-jumps onto a 15 cm step and stands on it (paper, step-jumping task), foothold discovered
robot: {kind: hyl}
terrain:
  kind: step
  params: {height: 0.15, edge_x: 0.125}
task:
  kind: jump
  params: {goal_height: 0.85, N: 50, h: 0.025}
recipe:
  kind: discovery
  # a last full phase every 5 ms (contacts hold every 5 ms); executed in MuJoCo its
  # foot still meets the box's front face between knots: the *-midpoint preset keeps
  # the path 1 cm clear and executes on the top (docs/transcriptions.md)
  params: {refine_h: 0.005}
