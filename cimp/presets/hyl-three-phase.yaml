description: HyL jump (as hyl-jump) through a hand-written three-phase pipeline - centroidal with a loose eps, full with a tight eps, sqpmethod polish
robot: {kind: hyl}
terrain: {kind: flat}
task:
  kind: jump
  params: {goal_height: 0.85, N: 50, h: 0.025}
pipeline:
  # 1. Explore: centroidal dynamics (no joint torques) with a loose eps.
  - name: centroidal
    dynamics: {kind: centroidal}
    relaxation: {kind: scholtes, params: {eps: 1.0e-3}}
    warmstart: {kind: standing}
  # 2. Full dynamics with a tight eps, from the centroidal plan (q, v, forces; tau by
  #    inverse dynamics).
  - name: full
    dynamics: {kind: full}
    relaxation: {kind: scholtes, params: {eps: 1.0e-5}}
    warmstart: {kind: centroidal_to_full}
  # 3. Polish with another solver. same_structure hands over the primal-dual iterate, so
  #    this phase must build the same NLP blocks as phase 2: same dynamics, contact,
  #    relaxation kind, transcription, terrain and grid (eps is an NLP parameter, not a
  #    block, so it may differ).
  - name: polish
    dynamics: {kind: full}
    relaxation: {kind: scholtes, params: {eps: 1.0e-5}}
    solver: {kind: sqpmethod, params: {max_iter: 50}}
    warmstart: {kind: same_structure}
