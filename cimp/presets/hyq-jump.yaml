description: HyQ jumps from standing towards a trunk 0.25 m above its standing height, lands and stands still (no contact schedule)
robot: {kind: hyq}
terrain: {kind: flat}
task:
  kind: trunk
  params: {rise: 0.25, N: 30, h: 0.03}
# derivatives: knots: IPOPT's Jacobian and Hessian built once per distinct knot (cimp.core.knots)
recipe: {kind: single, params: {solver: {kind: ipopt, params: {derivatives: knots}}}}
