description: HyL jumps from standing towards a trunk height no standing posture reaches (paper, jumping task)
robot: {kind: hyl}
terrain: {kind: flat}
task:
  kind: jump
  params: {goal_height: 0.85, N: 50, h: 0.025}
recipe: {kind: single}
