# Haptics defaults (docs/haptics.md explains every choice). Units as in the key names.
# Table I of the paper (friction constraint parameters) is blank; these are our values.
mapping:
  scale: 0.5            # robot metres per hand metre: 2 mm of hand = 1 mm of tip
  offset_mm: [0, 0, 0]  # set-point for the hand at the device origin (world frame)

# Guidance virtual fixture: gentle, felt as a drag that steers the hand back to the path.
gvf:
  f_C_N: 0.6            # sliding friction off the path (well below a hand's 3-5 N of comfort)
  f_S_N: 0.8            # breakaway 1.33 f_C: a light stiction holds the hand on the path
  v_s_mm_per_s: 10      # Stribeck velocity
  theta_apex_deg: 60    # free within +-30 deg of "towards the path"
  sigma0_N_per_mm: 0.6  # presliding stiffness: z_css = f_C / sigma0 = 1 mm of hand travel
  sigma1_Ns_per_mm: 0.005  # bristle damping (stable at 1 kHz: sigma1 * 1 ms / m_hand << 1)
  sigma2_Ns_per_mm: 0.001  # viscous: 0.1 N at 100 mm/s
  z_ba_ratio: 0.5       # breakaway at half the sliding deflection
  blend_mm: 1.0         # on the path the permitted direction turns along it
  range: {full_mm: 10, max_mm: 30}   # workspace distance from the path

# Forbidden-region virtual fixture: firm, resists motion into the wall.
frvf:
  f_C_N: 2.0
  f_S_N: 2.5
  v_s_mm_per_s: 10
  theta_apex_deg: 150   # motion within 75 deg of "away from the wall" is free
  sigma0_N_per_mm: 2.0  # z_css = 1 mm
  sigma1_Ns_per_mm: 0.01
  sigma2_Ns_per_mm: 0.002
  z_ba_ratio: 0.5
  range: {full_mm: 1, max_mm: 4}     # workspace distance from the anatomy

device:
  host_force_limit_N: 3.0     # the host saturates |F| (direction kept)
  device_force_limit_N: 3.0   # asked of the device at ARM (it applies min with its own)
  arm_ramp_ms: 200            # the limit rises linearly after ARM
  watchdog_ms: 20             # device drops forces without a valid FORCE for this long
  state_timeout_ms: 5         # host disarms without a STATE for this long

loop:
  rate_hz: 1000
  sched_fifo: true
  priority: 80
  lock_memory: true
  cpu: -1                     # -1: the last CPU
