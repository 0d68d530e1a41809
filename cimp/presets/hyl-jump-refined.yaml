description: HyL jump (as hyl-jump) on the 25 ms grid, then the full MPCC re-solved on a 5 ms grid (N = 250) warm-started from it; a plan whose knots and torques agree in continuous time (see docs/simulation.md)
robot: {kind: hyl}
terrain: {kind: flat}
task:
  kind: jump
  params: {goal_height: 0.85, N: 50, h: 0.025}
pipeline:
  - name: coarse
    relaxation: {kind: scholtes, params: {eps: 1.0e-4}}
    warmstart: {kind: standing}
  - name: fine
    N: 250
    h: 0.005
    relaxation: {kind: scholtes, params: {eps: 1.0e-4}}
    warmstart: {kind: resample}
