# Three vehicles on one layer of a 120 m square, for the cross-process
# agent tests: two minutes of lawnmower lanes in a weak current.
name: fleet3-comms
description: "fleet3 with the comms model on (60 m range, a shore gateway)"
seed: 3
duration_s: 120
time_step_s: 1
grid: {cells: [40, 40, 1], spacing_m: [3, 3, 2], origin_m: [0, 0, 2]}
map: {prior_mean: 10.0, prior_variance: 0.25, process_noise: 1.0e-5}
flow: {kind: uniform, velocity_m_s: [0.05, 0.02, 0]}
field:
  background: 10.0
  gradient_per_m: [0.005, 0.0, 0.0]
  blobs: [{center_m: [60, 60, 3], sigma_m: [15, 15, 5], amplitude: 1.0}]
terrain: {seabed_depth_m: 10}
vehicles:
  - {id: 1, start_m: [5, 20, 3], heading_deg: 0}
  - {id: 2, start_m: [5, 60, 3], heading_deg: 0}
  - {id: 3, start_m: [5, 100, 3], heading_deg: 0}
planner: {kind: lawnmower, lane_spacing_m: 20, cruise_speed_m_s: 1.0}
# Vehicles 1 and 3 (80 m apart) never hear each other; 2 hears both. The
# shore gateway hears a vehicle while it is within 60 m.
comms: {enabled: true, range_m: 60, loss_at_range: 0.5, shore_m: [0, 60, 0]}
