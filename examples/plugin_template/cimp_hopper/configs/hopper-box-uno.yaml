description: hopper-box by hand, the full phase polished by cimp's built-in Uno solver (filter SQP) from IPOPT's primal-dual solution, with the Fischer-Burmeister inequality relaxation
robot: {kind: hopper}
terrain:
  kind: step
  params: {height: 0.20, edge_x: 0.15, length: 1.0}
task:
  kind: hop
  params: {goal_x: 0.45, goal_height: 0.85, N: 50, h: 0.025}
pipeline:
  - name: centroidal
    dynamics: {kind: centroidal}
    relaxation: {kind: scholtes, params: {eps: 1.0e-4}}
    terrain:
      kind: smooth_step
      params: {height: 0.20, edge_x: 0.15, length: 1.0, smoothing: 0.02}
  - name: full
    relaxation: {kind: fb_inequality, params: {eps: 1.0e-4}}
    warmstart: {kind: centroidal_to_full}
  - name: polish
    relaxation: {kind: fb_inequality, params: {eps: 1.0e-4}}
    solver: {kind: uno, params: {preset: filtersqp, max_iterations: 100}}
    warmstart: {kind: same_structure}
