# Three vehicles in a 60 m square basin, small enough for the fleet to map
# it in ten minutes: for the take-over test (a vehicle stopped early leaves
# its third of the basin to the others).
name: basin3
description: 30 x 30 x 1 cells of 2 m, uniform current, three vehicles
seed: 3
duration_s: 600
time_step_s: 1
grid: {cells: [30, 30, 1], spacing_m: [2, 2, 2], origin_m: [0, 0, 2]}
map: {prior_mean: 10.0, prior_variance: 0.25, process_noise: 1.0e-5}
flow: {kind: uniform, velocity_m_s: [0.05, 0.02, 0]}
field:
  background: 10.0
  gradient_per_m: [0.005, 0.0, 0.0]
  blobs: [{center_m: [30, 30, 3], sigma_m: [10, 10, 5], amplitude: 1.0}]
terrain: {seabed_depth_m: 10}
vehicles:                         # one per third of the basin, across the lanes
  - {id: 1, start_m: [4, 10, 3], heading_deg: 0}
  - {id: 2, start_m: [4, 30, 3], heading_deg: 0}
  - {id: 3, start_m: [4, 50, 3], heading_deg: 0}
planner: {kind: lawnmower, lane_spacing_m: 4, cruise_speed_m_s: 1.0}
