# The vortex basin at its earlier scale, 40 m with 1 m cells
# (scenarios/vortex.yaml is now 240 m with 6 m cells). For
# the tests whose geometry is drawn for it: the ocean-model files of
# tests/ocean/ocean_files.py, an acoustic shore 200 m off, and the
# frontseat test's 300 s missions (the NMPC's lead over the lawnmower).
name: vortex40
description: Lid-driven cavity, 40 x 40 x 2 cells of 1 m, five vehicles
seed: 1
duration_s: 300
time_step_s: 1
geodetic_origin: {lat_deg: 41.52, lon_deg: -70.67}
grid:
  cells: [40, 40, 2]          # north, east, down
  spacing_m: [1, 1, 1]
  origin_m: [0, 0, 2]         # the top layer starts 2 m below the surface
map:
  prior_mean: 10.0            # degC, the basin's climatological mean
  prior_variance: 0.25        # degC^2: the true field differs from the prior mean by 0.48 degC RMS
  process_noise: 2.0e-6
  diffusivity_m2_s: 0.0       # the flow's own mixing is resolved
flow:
  kind: lid_driven_cavity
  lid_speed_m_s: 1.0          # the north edge moves east
  reynolds: 100
  solver_nodes: 65
field:
  units: degC
  background: 10.0
  gradient_per_m: [0.01, 0.0, -0.05]   # warmer to the north and near the surface
  blobs:
    - {center_m: [28, 12, 3], sigma_m: [5, 5, 2], amplitude: 1.5}   # a warm patch
    - {center_m: [10, 30, 3], sigma_m: [4, 6, 2], amplitude: -1.0}  # a cold one
sensor:
  noise_variance: 0.01        # degC^2: 0.1 degC, a CTD plus representativeness error
  rate_hz: 1
navigation:
  initial_sigma_m: 0.3        # launched from a surveyed point
  drift_fraction: 0.005       # DVL-aided INS: 0.5% of distance travelled
  random_walk_m2_per_s: 0.0005
  depth_sigma_m: 0.05         # pressure sensor
  gnss_sigma_m: 3.0
  acoustic_fix_interval_s: 2
  acoustic_sigma_m: 0.2
terrain: {seabed_depth_m: 8}
vehicles:
  - {id: 1, start_m: [2, 2, 2.5], heading_deg: 45, start_delay_s: 0}
  - {id: 2, start_m: [2, 2, 2.5], heading_deg: 45, start_delay_s: 2}
  - {id: 3, start_m: [2, 2, 2.5], heading_deg: 45, start_delay_s: 4}
  - {id: 4, start_m: [2, 2, 3.5], heading_deg: 45, start_delay_s: 6}
  - {id: 5, start_m: [2, 2, 3.5], heading_deg: 45, start_delay_s: 8}
planner:
  kind: nmpc
  horizon_steps: 15           # Hp, as in the paper
  flat_gain: 0.1
  flat_for_steps: 5
  flat_horizon_steps: 30
  sample_time_s: 1            # Ts
  alpha_info: 1.0
  alpha_coll: 10.0
  rho: 100.0
  safety_distance_m: 3.0
  lane_spacing_m: 2.0         # lawnmower: the sensor footprint with position doubt
comms:
  enabled: false
