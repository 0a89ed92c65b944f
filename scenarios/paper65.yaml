# The paper's timing case: the 65 x 43 x 16 grid on which the original
# NPSOL planner needed about 20 s per vehicle per solve. Same physics as
# channel3d on a larger area: 325 m x 215 m x 32 m, 5 m x 5 m x 2 m cells.
name: paper65
description: Timing case, 65 x 43 x 16 cells, open channel, three vehicles
seed: 65
duration_s: 600
time_step_s: 1
grid:
  cells: [65, 43, 16]
  spacing_m: [5, 5, 2]
  origin_m: [0, 0, 2]
map:
  prior_mean: 12.0
  prior_variance: 1.0
  process_noise: 1.0e-5
  diffusivity_m2_s: 0.05
flow:
  kind: channel
  mean_speed_m_s: 0.5
  turbulence_intensity: 0.15
  length_scale_m: 40
field:
  units: degC
  background: 12.0
  gradient_per_m: [0.0, 0.0, -0.04]
  blobs:
    - {center_m: [120, 100, 14], sigma_m: [30, 25, 6], amplitude: 1.0}
sensor:
  noise_variance: 0.01
navigation:
  acoustic_fix_interval_s: 60
vehicles:
  - {id: 1, start_m: [10, 100, 6],  heading_deg: 0}
  - {id: 2, start_m: [10, 110, 16], heading_deg: 0}
  - {id: 3, start_m: [10, 120, 26], heading_deg: 0}
planner:
  kind: nmpc
  safety_distance_m: 10.0
  lane_spacing_m: 10.0
