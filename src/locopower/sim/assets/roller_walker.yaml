# The built-in robot: the Roller-Walker (spec roller-walker.md; choices in assets/README.md).
# Every other robot file starts from these values: give only what differs.
# Units are in the names; triples are per joint [yaw, hip, knee].
name: roller-walker
body:
  total_mass_kg: 37.6              # spec; the body box gets what the legs leave (25.6 kg)
  half_size_m: [0.30, 0.15, 0.05]  # low, sprawling body: 0.60 x 0.30 x 0.10 m
  ride_height_m: 0.2025            # hip pitch axes and body centre above the floor
hips:                              # yaw axis of each leg in the body frame [x, y]
  FL_xy_m: [0.25, 0.15]
  FR_xy_m: [0.25, -0.15]
  HL_xy_m: [-0.25, 0.15]
  HR_xy_m: [-0.25, -0.15]
legs:                              # one leg: 3.0 kg with its wheel
  coxa_length_m: 0.06              # yaw axis to hip pitch axis (horizontal)
  thigh_length_m: 0.22
  shank_length_m: 0.22             # knee to wheel centre
  coxa_mass_kg: 0.8
  thigh_mass_kg: 1.0
  shank_mass_kg: 0.6
  ankle_mass_kg: 0.3               # passive ankle held level by a belt
wheel:
  radius_m: 0.0425                 # spec
  width_m: 0.024
  mass_kg: 0.3
workspace:                         # skating reach d along the axle: [d_offset, d_offset + span]
  d_offset_m: 0.22
  reach_span_m: 0.16               # spec: d0 <= 0.08 m
joints:
  yaw_limit_rad: 1.5707963267948966  # +-pi/2: beyond, the wheel faces backwards (spec: >= 0.4)
  hip_range_rad: [-1.0, 1.5]
  knee_range_rad: [-2.8, -0.3]     # knee-up 2R chain
servo:                             # PD with rate feed-forward on the IK targets
  kp_nm_per_rad: [3000.0, 3000.0, 3000.0]
  kv_nms_per_rad: [100.0, 100.0, 100.0]
motor:                             # spec section 5
  r_a_ohm: 2.27
  r_h_ohm: 55.8
  k_nm_per_a: 0.0118
  # not in the spec: calibrated to the hardware run (locopower/data/roller_walker_calibrated.json,
  # +-10 %); a 20 W-class coreless motor has about 1e-6 kg m^2
  rotor_inertia_kgm2: 2.109922836613072e-06
gears:
  ratios: [693.0, 863.0, 551.0]    # spec
  eta_forward: 0.5                 # spec's eta_g
  eta_back: null                   # coulomb gear: max(0, 2 - 1/eta_forward) = 0 (self-locking)
supply:
  voltage_v: 120.0                 # not in the spec: ~1.6x the peak need of the validated gaits
  current_a: 50.0                  # not in the spec: per drive; ~1.7x the validated corner's 29 A
  basal_power_w: 82.0              # spec study 6: body on a stand, legs off the ground
