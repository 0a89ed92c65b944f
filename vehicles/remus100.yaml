# REMUS 100, as published by T. I. Fossen: Handbook of Marine Craft
# Hydrodynamics and Motion Control, 2nd ed., Wiley 2021, section 8.4.2, and
# the remus100 model of his MIT-licensed Python Vehicle Simulator (its
# version of 2024 and later: two rudder fins and two stern planes of
# 0.00665 m^2 each, fins with a 0.1 s lag and a 15 deg limit, a yaw time
# constant of 1 s). Hull drag from Allen, Vorus and Prestero (2000).
# Length 1.6 m, diameter 0.19 m; the mass is that of the displaced prolate
# spheroid (31.0 kg, neutrally buoyant); 2.5 m/s at 1525 rpm in still
# water. At 900 rpm the published model turns with 10 deg of rudder on a
# circle of 28.1 m radius and settles at -7.12 deg of pitch after a 5 deg
# stern-plane step; the unit tests hold this file to those figures.
name: remus100
hull:
  length_m: 1.6
  diameter_m: 0.19
  water_density_kg_m3: 1026
  gravity_m_s2: 9.81
  cg_m: [0, 0, 0.02]          # centre of gravity from the body origin (CO), body axes
  cb_m: [0, 0, 0]             # centre of buoyancy from the CO
  buoyancy_to_weight: 1.0     # B / W; 1 is neutrally buoyant
  roll_added_inertia_ratio: 0.3   # A44 = 0.3 Ix
  drag_coefficient: 0.42      # Cd on the frontal area (Allen et al. 2000)
  wetted_area_fraction: 0.7   # lift/drag area S = 0.7 L D
  oswald_efficiency: 0.7
  crossflow_drag_2d: 1.197728834  # Hoerner's 2D cross-flow coefficient at B / 2T = 0.5
damping:
  surge_time_constant_s: 20
  sway_time_constant_s: 20
  heave_time_constant_s: 20
  roll_damping_ratio: 0.3
  pitch_damping_ratio: 0.8
  yaw_time_constant_s: 1
  low_speed_decay_s_per_m: 3  # surge and sway linear damping scale by exp(-3 U_r)
# The published fins have a first-order lag and no slew limit of their
# own: the rate bound here is the lag's fastest swing (from one limit to
# the other, 30 deg in 0.1 s), so it never binds.
rudder:
  lift_coefficient: 0.5
  area_m2: 0.0133             # two fins of 0.00665 m^2 (upper and lower)
  x_m: -0.8                   # at the tail
  max_angle_rad: 0.2617993878 # 15 deg
  max_rate_rad_s: 5.235987756 # 300 deg/s
  time_constant_s: 0.1
stern_plane:
  lift_coefficient: 0.7
  area_m2: 0.0133             # two fins of 0.00665 m^2 (port and starboard)
  x_m: -0.8
  max_angle_rad: 0.2617993878
  max_rate_rad_s: 5.235987756
  time_constant_s: 0.1
propeller:
  diameter_m: 0.14            # 5.5 inch
  thrust_deduction: 0.1
  wake_fraction: 0.056        # advance speed Va = 0.944 U
  kt_at_zero_advance: 0.4566  # Wageningen B3-71.8 (3 blades, blade-area ratio 0.718)
  kq_at_zero_advance: 0.0700
  kt_at_max_advance: 0.1798
  kq_at_max_advance: 0.0312
  max_advance_ratio: 0.6632   # 0.944 * 2.5 / (0.14 * 1525 / 60)
  roll_moment_scale: 0.1      # share of the propeller torque that rolls the hull; the
                              # reference model's later versions scale it by 1/10 to
                              # match experiments
  max_rpm: 1525
  max_rate_rpm_s: 3050        # the 1 s lag's fastest swing (published: no slew limit)
  time_constant_s: 1.0
# The vehicle's own autopilot (the frontseat's): heading and depth PDs and
# the setpoints it accepts. A REMUS 100 is rated to 100 m and cruises
# between 0.5 and 2.5 m/s.
autopilot:
  kp_heading: 1.0             # rudder (rad) per rad of heading error
  kd_heading: 2.0             # per rad/s of yaw rate
  kz: 0.2                     # pitch reference (rad) per m of depth error
  max_pitch_rad: 0.3          # 17 deg
  kp_pitch: 2.0               # stern plane (rad) per rad of pitch error
  kd_pitch: 1.0               # per rad/s of pitch rate
  min_depth_m: 0.5
  max_depth_m: 100
  min_speed_m_s: 0.5
  max_speed_m_s: 2.5
