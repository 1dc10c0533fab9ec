# CTRGuide scene: the embedded default (ctr::scene::defaultScene() is this text, built in).
# The paper's robot (Table II) in procedurally generated hydrocephalic lateral ventricles
# (ctrguide anatomy generate --preset hydrocephalus), entering the right frontal horn along a
# Kocher's-point-like trajectory and pointing posteriorly along the body; 13 cauterisation
# targets along the floor of the body and atrium (choroid plexus, SPEC 7).
# Schema: config/scenes/README.md. Millimetres and degrees, units in the key names.
name: generated-hydrocephalus
robot: default            # the embedded config/robots/paper-table2.yaml
anatomy:
  - generate: hydrocephalus
    voxel_mm: 1.0
    role: cavity_wall
base: generator           # the generator's frontal-horn entry landmark
targets: generator        # the generator's 13 floor targets
thresholds:
  d_col_mm: 1.0
  d_sta_deg: 5.0
  arc_step_fk_mm: 1.0
  arc_step_sta_mm: 2.0
  angle_step_sta_deg: 1.0
  lattice_step_mm: 1.0
