# CTRGuide scene: the paper's robot in the SPL atlas lateral ventricles dilated by 5 mm (a
# hydrocephalus stand-in, 93 mL; see ../shared/assets/anatomy/spl-brain-atlas/README.md).
# The mesh lives in ../shared and is not part of the project: tests and benchmarks skip this
# scene when ../shared is absent. Frame: the atlas's RAS millimetres.
# Base: right frontal horn at its foramen-of-Monro end (the point of largest clearance in the
# coronal slab y = 14 mm; of the slabs y = 10..38 mm tried it lets the most random
# configurations through), pointing posteriorly along the body; targets: 13 along the floor of the right body and atrium
# (y = 15 .. -30 mm), 2.5 mm above the floor or at most 8 mm below the slab's most open point.
name: spl-enlarged
robot: ../robots/paper-table2.yaml
anatomy:
  - file: ../../../shared/assets/anatomy/spl-brain-atlas/derived/spl_lateral_ventricles_LR_enlarged5mm_synthetic.stl
    units: mm
    role: cavity_wall
base:
  position_mm: [8.0, 14.0, 16.5]
  direction: [0.2065, -0.9529, -0.2223]
  roll_deg: 0
targets_mm:
  - [8.00, 15.00, 8.50]
  - [8.50, 11.25, 8.50]
  - [8.50, 7.50, 8.00]
  - [9.00, 3.75, 7.75]
  - [9.00, 0.00, 8.25]
  - [10.00, -3.75, 8.25]
  - [12.00, -7.50, 8.00]
  - [13.50, -11.25, 6.00]
  - [14.50, -15.00, 3.50]
  - [16.00, -18.75, 0.25]
  - [17.50, -22.50, -3.00]
  - [19.50, -26.25, -6.00]
  - [22.00, -30.00, -8.50]
thresholds:
  d_col_mm: 1.0
  d_sta_deg: 5.0
  arc_step_fk_mm: 1.0
  arc_step_sta_mm: 2.0
  angle_step_sta_deg: 1.0
  lattice_step_mm: 1.0
