name: fuzz-cube
anatomy:
  - file: cube.stl
    units: mm
    role: cavity_wall
base:
  position_mm: [0, 0, -15]
  direction: [0, 0, 1]
  roll_deg: 0
targets_mm:
  - [0, 0, 5]
  - [5, 5, 0]
thresholds:
  d_col_mm: 1.0
  d_sta_deg: 5.0
  lattice_step_mm: 2.0
  grid_step_mm: 2.0
