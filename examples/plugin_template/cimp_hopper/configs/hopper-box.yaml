description: the planar hopper hops forward onto a 20 cm box and stands on it; no contact schedule is given
robot: {kind: hopper}
terrain:
  kind: step
  params: {height: 0.20, edge_x: 0.15, length: 1.0}
task:
  kind: hop
  # goal_x 0.45. How this plan ends depends on the local optimum IPOPT reaches, and that
  # moves with the rounding of the model's functions: with the current dynamics, 0.45 ends
  # standing still (the last 5 knots carry 1.00-1.08 body weights), 0.455 and 0.48 carry
  # up to 1.16-1.18 there, 0.47 nearly lifts off and 0.465 stops at max_iter (with the
  # former world-frame dynamics 0.45 re-placed the foot and 0.46 ended cleanly).
  params: {goal_x: 0.45, goal_height: 0.85, N: 50, h: 0.025}
recipe: {kind: hierarchical}
