description: the planar hopper hops forward onto a 20 cm box and stands on it; no contact schedule is given
robot: {kind: hopper}
terrain:
  kind: step
  params: {height: 0.20, edge_x: 0.15, length: 1.0}
task:
  kind: hop
  # goal_x 0.46: at 0.45 the local optimum IPOPT reaches re-places the foot by a small
  # hop in the last knots (a near lift-off three knots before the end)
  params: {goal_x: 0.46, goal_height: 0.85, N: 50, h: 0.025}
recipe: {kind: hierarchical}
