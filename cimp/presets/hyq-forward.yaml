description: HyQ moves its trunk 0.6 m forward on flat ground in 1.2 s and stands at the end; the gait (which feet are in contact when) is the optimizer's
robot: {kind: hyq}
terrain: {kind: flat}
task:
  kind: trunk
  params: {forward: 0.6, forward_weight: 10.0, terminal_forward_weight: 100.0, N: 30, h: 0.04}
# derivatives: knots: IPOPT's Jacobian and Hessian built once per distinct knot (cimp.core.knots)
# mumps_permuting_scaling 0: MUMPS factors the KKT matrix without its MC64 permutation and
# scaling step: the same iterations to the same plan, a shorter solve (docs/quadruped.md)
# compile: background: the first run builds and solves uncompiled while a detached process
# compiles the knot Functions into the cache; later runs load them (CIMP_COMPILE=0: off)
recipe: {kind: single, params: {solver: {kind: ipopt, params: {derivatives: knots, compile: background, options: {mumps_permuting_scaling: 0}}}}}
