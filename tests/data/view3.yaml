# The live view's browser test: a 60 m square basin in two layers with a
# gentle lid-driven eddy (streamlines to draw, slow enough for a vehicle to
# go where the operator asks), three NMPC vehicles from three corners.
name: view3
description: 30 x 30 x 2 cells of 2 m, a gentle eddy, three vehicles
seed: 5
duration_s: 240
time_step_s: 1
# Placed on the Earth, so the view shows latitudes and longitudes.
geodetic_origin: {lat_deg: 41.52, lon_deg: -70.67}
grid: {cells: [30, 30, 2], spacing_m: [2, 2, 2], origin_m: [0, 0, 2]}
map: {prior_mean: 10.0, prior_variance: 0.25, process_noise: 1.0e-5}
flow: {kind: lid_driven_cavity, lid_speed_m_s: 0.15, reynolds: 50, solver_nodes: 33}
field:
  background: 10.0
  gradient_per_m: [0.005, 0.0, -0.05]
  blobs: [{center_m: [30, 30, 3], sigma_m: [10, 10, 3], amplitude: 1.0}]
terrain: {seabed_depth_m: 10}
sensor: {noise_variance: 0.01, rate_hz: 1}
vehicles:
  - {id: 1, start_m: [6, 6, 3], heading_deg: 45}
  - {id: 2, start_m: [6, 54, 3], heading_deg: 315}
  - {id: 3, start_m: [54, 30, 5], heading_deg: 180}
planner: {kind: nmpc, horizon_steps: 15, sample_time_s: 1, safety_distance_m: 3.0}
