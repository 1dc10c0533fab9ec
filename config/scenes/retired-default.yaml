# CTRGuide scene: the RETIRED embedded default (the default until 2026-12; APP.md 1 retired it:
# its targets lie 3-6 mm apart in one easy region, so guidance can only be a detour). Kept so
# that the earlier measurements (docs/study.md, docs/roadmap.md) can be repeated.
# The paper's robot (Table II) in procedurally generated, severely hydrocephalic lateral
# ventricles, the sheath entering the right lateral ventricle at the front of the body along a
# Kocher's-point-like trajectory (down and back), 13 cauterisation targets along the lower part
# of the body (choroid plexus, SPEC 7), anterior to posterior. How the enlargement, the base pose,
# the targets and the start were chosen, and what was measured: config/scenes/README.md.
# Schema: config/scenes/README.md. Millimetres and degrees, units in the key names.
name: generated-hydrocephalus
# The robot this scene was designed for (base pose, targets, start): the Table II robot with
# physical transmissions, which was the default robot when it was made. It keeps that robot
# until the default scene is remade for the default robot (config/scenes/README.md).
robot: paper-table2-transmission  # embedded config/robots/paper-table2-transmission.yaml
anatomy:
  - generate: hydrocephalus
    voxel_mm: 1.0
    enlargement: 2.5      # cross-sections 2.5x the hydrocephalus preset's (README: why)
    role: cavity_wall
base:
  position_mm: [26.0, 2.0, 0.0]
  direction: [0.0, -0.7071, -0.7071]
  roll_deg: 0
# ctrguide scene check --scene <this> --roadmap R --suggest-targets 13 --min-candidates 10
#   --floor-max-mm 12, R = roadmap build --vertices 200000 --seed 11 (README)
targets_mm:
  - [30.46, 6.50, 6.22]
  - [21.27, 3.99, 1.09]
  - [15.01, 3.03, 0.76]
  - [18.34, 1.60, -1.69]
  - [14.09, 0.38, -3.49]
  - [16.00, -0.44, -0.73]
  - [13.10, -1.77, -1.79]
  - [16.21, -3.19, -4.32]
  - [13.29, -4.00, -6.71]
  - [10.02, -6.00, -7.37]
  - [13.33, -6.71, -6.92]
  - [11.17, -8.75, -7.69]
  - [6.29, -10.32, -2.03]
start:                    # roadmap vertex 22654 of that build: most retracted of its largest component
  phi_mm: [12.609743, 56.571883, 40.741066]
  alpha_tip_deg: [-101.127076, 82.562754, 109.516223, 78.147944]
roadmap:                  # how this scene's roadmaps were built: the paper's schedule, mutual
  gamma_phi: [0.12, 0.25, 0.35, 0.70, 0.90]
  edges: mutual
thresholds:
  d_col_mm: 1.0
  d_sta_deg: 5.0
  arc_step_fk_mm: 1.0
  arc_step_sta_mm: 2.0
  angle_step_sta_deg: 1.0
  lattice_step_mm: 1.0
