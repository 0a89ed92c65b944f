# basin3 in still water with a field that barely changes (process noise
# 1e-7 degC^2/s): the one shipped case where a fleet can remove 90% of the
# prior variance, so the final stage (80% to 90%) is measured
# (`./auvmap bench mission --scenario tests/data/basin3-still.yaml
# --duration 1800`). With a current the water leaves the basin faster than
# the fleet can map it.
name: basin3-still
description: 30 x 30 x 1 cells of 2 m, still water, three vehicles
seed: 3
duration_s: 600
time_step_s: 1
grid: {cells: [30, 30, 1], spacing_m: [2, 2, 2], origin_m: [0, 0, 2]}
map: {prior_mean: 10.0, prior_variance: 0.25, process_noise: 1.0e-7}
flow: {kind: uniform, velocity_m_s: [0, 0, 0]}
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
