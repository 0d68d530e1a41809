description: HyL jump (as hyl-jump) from the lift warm start (a ballistic trunk-height sketch lifted to joints by placo IK)
robot: {kind: hyl}
terrain: {kind: flat}
task:
  kind: jump
  params: {goal_height: 0.85, N: 50, h: 0.025}
pipeline:
  - name: full
    relaxation: {kind: scholtes, params: {eps: 1.0e-4}}
    solver: {kind: ipopt}
    warmstart:
      kind: lift
      params: {source: ballistic, push_time: 0.1, takeoff_margin: 0.002}
