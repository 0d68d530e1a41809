description: HyQ jumps from standing towards a trunk 0.25 m above its standing height, lands and stands still (no contact schedule)
robot: {kind: hyq}
terrain: {kind: flat}
task:
  kind: trunk
  params: {rise: 0.25, N: 30, h: 0.03}
# perturb_always_cd: IPOPT regularizes the constraint block of every KKT matrix (not only
# the ones it finds singular); on this plan 115 iterations instead of 186, same optimum
recipe:
  kind: single
  params: {solver: {kind: ipopt, params: {options: {perturb_always_cd: "yes"}}}}
