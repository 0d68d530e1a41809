description: HyQ jumps from standing towards a trunk 0.25 m above its standing height, lands and stands still (no contact schedule)
robot: {kind: hyq}
terrain: {kind: flat}
task:
  kind: trunk
  params: {rise: 0.25, N: 30, h: 0.03}
# derivatives: knots: IPOPT's Jacobian and Hessian built once per distinct knot (cimp.core.knots)
# mumps_permuting_scaling 0: MUMPS factors the KKT matrix without its MC64 permutation and
# scaling step: the same iterations to the same plan, a shorter solve (docs/quadruped.md)
# compile: background: the first run builds and solves uncompiled while a detached process
# compiles the knot Functions into the cache; later runs load them (CIMP_COMPILE=0: off)
recipe: {kind: single, params: {solver: {kind: ipopt, params: {derivatives: knots, compile: background, options: {mumps_permuting_scaling: 0}}}}}
