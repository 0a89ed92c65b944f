# The paper's open turbulent 3D case (Section V): water enters the south
# face at 0.5 m/s on average and leaves the north face, with seeded
# divergence-free turbulence; three vehicles spread in depth ride the flow.
#
# Scale: a 210 m x 320 m x 32 m stretch of a tidal channel with 5 m cells
# horizontally and 2 m vertically (a 1 m/s vehicle crosses a cell in 5 s);
# eddies of about 40 m, 15% turbulence intensity.
name: channel3d
description: Open channel, 42 x 64 x 16 cells, three vehicles in depth
seed: 3
duration_s: 900
time_step_s: 1
# Where the grid's NED origin lies on the Earth, for drivers that speak
# latitude and longitude (the huxley backseat interface): a site in
# Buzzards Bay, Massachusetts.
geodetic_origin: {lat_deg: 41.52, lon_deg: -70.67}
grid:
  cells: [42, 64, 16]
  spacing_m: [5, 5, 2]
  origin_m: [0, 0, 2]
map:
  prior_mean: 12.0
  prior_variance: 0.3         # the true field differs from the prior mean by 0.53 RMS
  process_noise: 1.0e-5
  diffusivity_m2_s: 0.05      # unresolved turbulent mixing
flow:
  kind: channel
  mean_speed_m_s: 0.5
  turbulence_intensity: 0.15
  length_scale_m: 40
  modes: 48
  time_varying: false
field:
  units: degC
  background: 12.0
  gradient_per_m: [0.0, 0.002, -0.04]
  blobs:
    - {center_m: [60, 160, 12], sigma_m: [25, 30, 6], amplitude: 1.2}   # an effluent plume
sensor:
  noise_variance: 0.01
  rate_hz: 1
navigation:
  initial_sigma_m: 1.0
  drift_fraction: 0.005
  random_walk_m2_per_s: 0.001
  depth_sigma_m: 0.1
  gnss_sigma_m: 3.0
  acoustic_fix_interval_s: 60 # USBL from the support ship
  acoustic_sigma_m: 2.0
vehicles:
  - {id: 1, start_m: [10, 160, 6],  heading_deg: 0}
  - {id: 2, start_m: [10, 150, 16], heading_deg: 0}
  - {id: 3, start_m: [10, 170, 26], heading_deg: 0}
planner:
  kind: nmpc
  horizon_steps: 15
  sample_time_s: 1
  safety_distance_m: 10.0
  lane_spacing_m: 10.0
comms:
  enabled: false
