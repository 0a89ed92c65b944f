# The paper's vortex case (Section V): a nearly 2D lid-driven cavity mapped
# by five AUVs that start from one point with one heading and small delays.
#
# Scale: a 240 m x 240 m harbour basin with 6 m cells, so the REMUS 100
# (which turns on about 48 m at 1 m/s with full rudder) flies a lawnmower:
# each of five vehicles' 48 m strips holds lanes one cell apart, flown a
# turning circle apart in turn. Two 1 m layers between 2 m and 4 m depth (a
# REMUS 100 holds depth to about 0.1 m). The lid (a wind-driven surface
# current along the north wall) moves at 0.25 m/s, mean speed about
# 0.06 m/s; Re = 100 means an eddy viscosity of 0.6 m^2/s. In 3600 s the
# NMPC's fleet takes the map to about 98% of the best attainable
# information, the lawnmower to about 91% (docs/benchmarks.md).
name: vortex
description: Lid-driven cavity, 40 x 40 x 2 cells of 6 m, five vehicles
seed: 1
duration_s: 3600
time_step_s: 1
# Where the grid's NED origin lies on the Earth, for drivers that speak
# latitude and longitude (the huxley backseat interface): a site in
# Buzzards Bay, Massachusetts.
geodetic_origin: {lat_deg: 41.52, lon_deg: -70.67}
grid:
  cells: [40, 40, 2]          # north, east, down
  spacing_m: [6, 6, 1]
  origin_m: [0, 0, 2]         # the top layer starts 2 m below the surface
map:
  prior_mean: 10.0            # degC, the basin's climatological mean
  prior_variance: 0.25        # degC^2: the true field differs from the prior mean by 0.48 degC RMS
  # degC^2/s: model error of the carried map. A map started from the
  # truth and carried with no measurements errs by 0.0018 degC^2 after
  # 3600 s and 0.011 after 7200 s (`./auvmap bench mission
  # --transport-error --duration 7200`); with 2e-6 the maps of the 3600 s
  # mission are honest (consistency 0.63 NMPC, 0.79 lawnmower, seed 1).
  process_noise: 2.0e-6
  diffusivity_m2_s: 0.0       # the flow's own mixing is resolved
flow:
  kind: lid_driven_cavity
  lid_speed_m_s: 0.25         # the north edge moves east
  reynolds: 100
  solver_nodes: 65
field:
  units: degC
  background: 10.0
  gradient_per_m: [0.00167, 0.0, -0.05]   # warmer to the north and near the surface
  blobs:
    - {center_m: [168, 72, 3], sigma_m: [30, 30, 2], amplitude: 1.5}   # a warm patch
    - {center_m: [60, 180, 3], sigma_m: [24, 36, 2], amplitude: -1.0}  # a cold one
sensor:
  noise_variance: 0.01        # degC^2: 0.1 degC, a CTD plus representativeness error
  rate_hz: 1
navigation:
  initial_sigma_m: 0.3        # launched from a surveyed point
  drift_fraction: 0.005       # DVL-aided INS: 0.5% of distance travelled
  random_walk_m2_per_s: 0.0005
  depth_sigma_m: 0.05         # pressure sensor
  gnss_sigma_m: 3.0
  # Long-baseline acoustic positioning from transponders on the basin's
  # walls: a fix every 2 s with 0.2 m error, as a harbour LBL gives over a
  # few hundred metres. A map needs position errors well below its cell
  # size: by dead reckoning alone the error grows by metres within the
  # hour, and each sample then spreads over many cells.
  acoustic_fix_interval_s: 2
  acoustic_sigma_m: 0.2
# The basin is 8 m deep; the map covers the water between 2 m and 4 m.
# (With the seabed at the grid's bottom face, the planner's 1 m clearance
# above the seabed would hold the vehicles at 3 m, the boundary between
# the two layers, and the lower layer would never be measured at its
# centre.)
terrain: {seabed_depth_m: 8}
vehicles:
  - {id: 1, start_m: [12, 12, 2.5], heading_deg: 45, start_delay_s: 0}
  - {id: 2, start_m: [12, 12, 2.5], heading_deg: 45, start_delay_s: 2}
  - {id: 3, start_m: [12, 12, 2.5], heading_deg: 45, start_delay_s: 4}
  - {id: 4, start_m: [12, 12, 3.5], heading_deg: 45, start_delay_s: 6}
  - {id: 5, start_m: [12, 12, 3.5], heading_deg: 45, start_delay_s: 8}
planner:
  kind: nmpc
  horizon_steps: 15           # Hp, as in the paper
  # The variable-length horizon: once the gain along the warm start has
  # stayed below flat_gain for flat_for_steps solves, the horizon grows to
  # flat_horizon_steps and its end is drawn toward the remaining unknown.
  # Past 90% of the information the gain is flat in about half of the
  # solves.
  flat_gain: 0.1
  flat_for_steps: 5
  flat_horizon_steps: 30
  sample_time_s: 1            # Ts
  alpha_info: 1.0
  alpha_coll: 10.0
  rho: 100.0
  safety_distance_m: 3.0
  lane_spacing_m: 6.0         # lawnmower: one cell
comms:
  enabled: false
