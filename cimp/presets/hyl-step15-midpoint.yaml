description: HyL step-jumps onto a 15 cm step (as hyl-step15) on the 25 ms grid alone, its full phase transcribed with the midpoint scheme, the foot's path between knots kept 1 cm clear of the box's front face (see docs/transcriptions.md)
robot: {kind: hyl}
terrain:
  kind: step
  params: {height: 0.15, edge_x: 0.125}
task:
  kind: jump
  params: {goal_height: 0.85, N: 50, h: 0.025}
recipe:
  kind: discovery
  params:
    # the foot's path between knots (a polyline through one sample per interval) keeps
    # 1 cm from the box's front face: a margin for the executed motion's tracking error
    transcription: {kind: midpoint, params: {clearance_samples: 1, clearance_margin: 0.01}}
