description: HyL jump (as hyl-jump) solved by fatrop on the stage-wise layout, then polished by a few warm IPOPT iterations to the check's tolerances
robot: {kind: hyl}
terrain: {kind: flat}
task:
  kind: jump
  params: {goal_height: 0.85, N: 50, h: 0.025}
pipeline:
  - name: fatrop
    transcription: {kind: backward_euler, params: {layout: stagewise}}
    relaxation: {kind: scholtes, params: {eps: 1.0e-4}}
    solver: {kind: fatrop}
    warmstart: {kind: standing}
  - name: polish
    transcription: {kind: backward_euler, params: {layout: stagewise}}
    relaxation: {kind: scholtes, params: {eps: 1.0e-4}}
    solver: {kind: ipopt}
    warmstart: {kind: same_structure}
