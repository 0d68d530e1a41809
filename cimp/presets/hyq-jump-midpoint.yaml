description: HyQ jump (as hyq-jump), re-solved with the midpoint transcription from the backward-Euler plan so that knots, velocities and torques agree in continuous time, at rest over its last 6 knots (see docs/quadruped.md)
robot: {kind: hyq}
terrain: {kind: flat}
task:
  kind: trunk
  # rest_knots 6: the midpoint optimum hops to keep the trunk near the goal after landing;
  # five intervals at rest make it stand on its weight over the last knots (zero
  # acceleration there) instead of ending in a hop
  params: {rise: 0.25, N: 30, h: 0.03, rest_knots: 6}
pipeline:
  # 1. The backward-Euler plan from standing: a good guess of the jump. (The midpoint
  #    phase alone from standing ends in a lower jump, apex rise 0.21 m.)
  - name: euler
    relaxation: {kind: scholtes, params: {eps: 1.0e-4}}
    warmstart: {kind: standing}
    # IPOPT's Jacobian and Hessian built once per distinct knot (cimp.core.knots); MUMPS
    # without its MC64 permutation, compiled in the background for later runs (as hyq-jump)
    solver: {kind: ipopt, params: {derivatives: knots, compile: background, options: {mumps_permuting_scaling: 0}}}
  # 2. The same grid and task with the midpoint scheme, from the backward-Euler knots.
  - name: midpoint
    transcription: {kind: midpoint}
    relaxation: {kind: scholtes, params: {eps: 1.0e-4}}
    warmstart: {kind: resample}
    solver: {kind: ipopt, params: {derivatives: knots, compile: background, options: {mumps_permuting_scaling: 0}}}
