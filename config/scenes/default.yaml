# CTRGuide scene: the embedded default (ctr::scene::defaultScene() is this text, built in).
# A task like the authors' (APP.md 1; their scene: ../shared/assets/anatomy/tro2015-ventriclesHC):
# the paper's robot (Table II, the authors' convention) in procedurally generated ventricles of
# long-standing severe hydrocephalus, ~299 mL in two lateral lobes joined by a window in the
# septum (a narrowing at the midline); the sheath enters the roof of the right frontal horn along
# a Kocher's-point-like axis (down, medially, a little back); 13 targets 10-18 mm apart on a
# 161 mm route, the first six on the right side, the last six across the midline on the left.
# How the anatomy, the base pose, the targets and the schedule were chosen, what was measured,
# and the same statistics of the authors' scene beside them: config/scenes/README.md.
# Schema: config/scenes/README.md. Millimetres and degrees, units in the key names.
name: generated-two-lobes
robot: default            # the embedded paper-table2 (transmission: none)
anatomy:
  - generate: severe-hydrocephalus
    voxel_mm: 1.0
    enlargement: 1.5      # 299 mL (the authors' ventricles: 297 mL)
    septum: fenestrated   # the lobes joined by a window at the front of the bodies
    role: cavity_wall
base:                     # ~7 mm below the roof of the right frontal horn, 31 deg from vertical
  position_mm: [12.0, 20.0, 33.0]
  direction: [-0.45, -0.25, -0.86]
  roll_deg: 0
# ctrguide scene check --scene <this> --roadmap R --suggest-route 13 --min-candidates 3,
#   R = roadmap build --scene <this, one placeholder target [15, 6, 10] instead of the 13>
#   --vertices 200000 --seed 11 --gamma 0.5,0.7,1.0 (README); legs 10.5-17.8 mm, route 160.6 mm
targets_mm:
  - [3.87, 4.81, 13.73]
  - [3.69, 12.67, 21.30]
  - [3.55, 22.10, 16.16]
  - [5.86, 21.13, 3.55]
  - [8.28, 11.40, 7.16]
  - [12.41, 1.13, 8.22]
  - [-1.55, 12.15, 9.62]
  - [-6.18, 21.82, 9.46]
  - [-8.96, 4.82, 11.61]
  - [-16.53, 16.12, 5.49]
  - [-19.07, 6.43, 8.73]
  - [-21.27, -3.13, 21.27]
  - [-20.38, -11.88, 35.81]
# start: none given: the retracted robot (all zeros), as the authors' task starts
roadmap:                  # (5)'s schedule: README says why
  gamma_phi: [0.5, 0.7, 1.0]
  edges: mutual
thresholds:
  d_col_mm: 1.0
  d_sta_deg: 5.0
  arc_step_fk_mm: 1.0
  arc_step_sta_mm: 2.0
  angle_step_sta_deg: 1.0
  lattice_step_mm: 1.0
