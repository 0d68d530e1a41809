description: HyL jump (as hyl-jump) on the 25 ms grid, re-solved with the midpoint transcription from the backward-Euler plan, so that knots, velocities and torques agree in continuous time (see docs/transcriptions.md)
robot: {kind: hyl}
terrain: {kind: flat}
task:
  kind: jump
  params: {goal_height: 0.85, N: 50, h: 0.025}
pipeline:
  # 1. The paper's backward-Euler plan from standing: a good guess of the jump. (The
  #    midpoint phase alone from standing ends in a worse local optimum, a lower jump.)
  - name: euler
    relaxation: {kind: scholtes, params: {eps: 1.0e-4}}
    warmstart: {kind: standing}
  # 2. The same grid and task with the midpoint scheme, from the backward-Euler knots.
  - name: midpoint
    transcription: {kind: midpoint}
    relaxation: {kind: scholtes, params: {eps: 1.0e-4}}
    warmstart: {kind: resample}
