# CTRGuide scene: the paper's robot in the SPL atlas lateral ventricles of a healthy adult
# (19.6 mL, with the septum pellucidum as a forbidden structure; see
# ../shared/assets/anatomy/spl-brain-atlas/README.md). Not part of the project: tests and
# benchmarks skip this scene when ../shared is absent. Frame: the atlas's RAS millimetres.
# Healthy ventricles are narrow for this robot: the frontal horn nowhere leaves the 3.3 mm the
# bare base needs (outer radius 1.25 + margin 1.08 + d_col threshold 1 mm), so the base stands
# at the foramen of Monro end of it (y = 14 mm), pointing posteriorly along the body; few random
# configurations fit (under 1% at gamma 1).
name: spl-normal
robot: ../robots/paper-table2.yaml
anatomy:
  - file: ../../../shared/assets/anatomy/spl-brain-atlas/derived/spl_lateral_ventricles_LR_watertight.stl
    units: mm
    role: cavity_wall
  - file: ../../../shared/assets/anatomy/spl-brain-atlas/derived/spl_septum_pellucidum_watertight.stl
    units: mm
    role: forbidden_structure
base:
  position_mm: [4.5, 14.0, 13.5]
  direction: [0.3091, -0.9510, 0.0]
  roll_deg: 0
targets_mm:
  - [4.50, 15.00, 6.50]
  - [5.00, 11.25, 8.00]
  - [4.50, 7.50, 10.00]
  - [5.50, 3.75, 12.00]
  - [8.00, 0.00, 13.25]
  - [10.00, -3.75, 13.25]
  - [12.00, -7.50, 13.25]
  - [13.50, -11.25, 12.25]
  - [14.50, -15.00, 9.75]
  - [16.00, -18.75, 6.75]
  - [17.50, -22.50, 3.50]
  - [19.00, -26.25, -2.25]
  - [22.50, -30.00, -6.25]
thresholds:
  d_col_mm: 1.0
  d_sta_deg: 5.0
  arc_step_fk_mm: 1.0
  arc_step_sta_mm: 2.0
  angle_step_sta_deg: 1.0
  lattice_step_mm: 1.0
