description: HyL step-jumps onto a 10 cm step (as hyl-step10) on the 25 ms grid alone, its full phase transcribed with the midpoint scheme (see docs/transcriptions.md)
robot: {kind: hyl}
terrain:
  kind: step
  params: {height: 0.10, edge_x: 0.125}
task:
  kind: jump
  params: {goal_height: 0.80, N: 50, h: 0.025}
recipe:
  kind: discovery
  # Clearance at the knots only: with clearance_samples >= 1 this step's optimum becomes a
  # low first hop that grazes the box corner, which the executed motion then hits
  # (measured in benchmarks/fidelity.py, docs/transcriptions.md).
  params:
    transcription: {kind: midpoint}
