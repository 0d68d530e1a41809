description: HyQ climbs onto a 10 cm box whose front edge is 0.15 m ahead of its front feet and stands on it with all four feet (footholds discovered, no contact schedule)
robot: {kind: hyq}
terrain:
  kind: step
  # front feet stand at x = 0.3708 m: the edge is 0.15 m ahead of them
  params: {height: 0.10, edge_x: 0.5208, length: 1.5, width: 1.0}
task:
  kind: trunk
  # trunk 1.0 m forward: the hind feet (x = -0.37 at the start) end 0.11 m past the edge
  # N = 40, h = 0.05 s (2.0 s): on 1.2 s the full phase stalled short of the box
  params: {rise: 0.10, forward: 1.0, forward_weight: 10.0, terminal_forward_weight: 100.0,
           N: 40, h: 0.05}
# derivatives: knots: IPOPT's Jacobian and Hessian built once per distinct knot (cimp.core.knots)
# compile: background: the first run builds and solves uncompiled while a detached process
# compiles the knot Functions into the cache; later runs load them (CIMP_COMPILE=0: off)
# max_iter 3000: a 12 cm box 0.20 m ahead (terrain only) needs 2 146 iterations in the first
# exploration solve; this box's phases all end within 1 000, so its plan is unchanged
# stages: the centroidal exploration solves with eps 1e-2, then 1e-3, then 1e-4, each solve
# from the one before (an eps schedule: 265 iterations; at eps = 1e-4 alone it took 660)
# continuation: the full plan ends with the hind feet on the ground against the box's front
# face; re-solved on a 8 cm ramp with the terminal posture pulling the feet under the hips,
# then on the exact box again, it ends with all four feet on the top (docs/quadruped.md)
recipe:
  kind: discovery
  params:
    solver: {kind: ipopt, params: {derivatives: knots, compile: background, max_iter: 3000}}
    stages: [{eps: [1.0e-2, 1.0e-3, 1.0e-4]}]
    continuation: {smoothing: 0.08, task_params: {terminal_weight: 10.0}}
