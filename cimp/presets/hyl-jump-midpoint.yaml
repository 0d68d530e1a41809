description: HyL jump (as hyl-jump) on the 25 ms grid with the midpoint transcription, whose knots, velocities and torques agree in continuous time (see docs/transcriptions.md)
robot: {kind: hyl}
terrain: {kind: flat}
task:
  kind: jump
  params: {goal_height: 0.85, N: 50, h: 0.025}
recipe:
  kind: single
  params: {transcription: {kind: midpoint}}
