description: HyL jump (as hyl-jump), solved by IPOPT and then polished by casadi's exact-Hessian sqpmethod from IPOPT's primal-dual solution
robot: {kind: hyl}
terrain: {kind: flat}
task:
  kind: jump
  params: {goal_height: 0.85, N: 50, h: 0.025}
pipeline:
  - name: ipopt
    relaxation: {kind: scholtes, params: {eps: 1.0e-4}}
    solver: {kind: ipopt}
    warmstart: {kind: standing}
  - name: polish
    relaxation: {kind: scholtes, params: {eps: 1.0e-4}}
    solver: {kind: sqpmethod, params: {max_iter: 50}}
    warmstart: {kind: same_structure}
