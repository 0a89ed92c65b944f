# Three vehicles launched beside a shore gateway at one corner of a 600 m
# square, for the communication-range layer's test: the unmeasured water
# draws the NMPC's vehicles across the basin, beyond the gateway's 150 m
# (a REMUS 100 turns on a circle of about 48 m at cruise).
name: fleet3-touch
description: "40 x 40 x 1 cells of 15 m, a weak current, a shore gateway at a corner (150 m range)"
seed: 3
duration_s: 600
time_step_s: 1
grid: {cells: [40, 40, 1], spacing_m: [15, 15, 2], origin_m: [0, 0, 2]}
map: {prior_mean: 10.0, prior_variance: 0.25, process_noise: 1.0e-6}
flow: {kind: uniform, velocity_m_s: [0.03, 0.01, 0]}
field:
  background: 10.0
  gradient_per_m: [0.001, 0.0, 0.0]
  blobs: [{center_m: [400, 400, 3], sigma_m: [75, 75, 5], amplitude: 1.0}]
terrain: {seabed_depth_m: 10}
vehicles:
  - {id: 1, start_m: [20, 40, 3], heading_deg: 45}
  - {id: 2, start_m: [30, 30, 3], heading_deg: 45}
  - {id: 3, start_m: [40, 20, 3], heading_deg: 45}
planner:
  kind: nmpc
  horizon_steps: 15
  sample_time_s: 1
  alpha_info: 1.0
  alpha_coll: 10.0
  rho: 100.0
  safety_distance_m: 4.0
  alpha_comms: 0.0            # the test turns the layer on
  comms_range_m: 130          # the layer's range: 20 m inside the modems' 150 m
comms: {enabled: true, range_m: 150, loss_at_range: 0.5, shore_m: [0, 0, 0]}
