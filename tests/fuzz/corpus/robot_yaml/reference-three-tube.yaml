# CTRGuide robot file: the three-tube reference robot of SPEC 1.5 D (test vectors).
# Schema: config/robots/README.md. Tubes innermost first; millimetres, units in the key names.
#
# Three plain tubes (no `sections` key): each translates on its own and is modelled as a
# one-tube FC section whose phi is its extension beyond the next outer tube's distal end (the
# outermost: beyond the base plane). kappa 10 /m = 0.01 /mm; E = 50 GPa; nu = 0.33.
#
# Joint limits (not given by SPEC 1.5 D, chosen here): the two inner tubes may stand out by up
# to their curved length beyond the tube around them, the outermost tube by its whole length
# (clamp at the base plane). The test vectors use phi = (25, 25, 50) mm and (15, 45, 70) mm.
name: reference-three-tube
description: "SPEC 1.5 D: three curved tubes, kappa 10 /m, E 50 GPa"
poisson_ratio: 0.33

tubes:
  - name: tube1
    length_mm: 250
    curved_length_mm: 100
    curvature_per_mm: 0.01
    youngs_modulus_gpa: 50
    outer_diameter_mm: 1.111
    inner_diameter_mm: 0.86
    phi_max_mm: 100
  - name: tube2
    length_mm: 175
    curved_length_mm: 75
    curvature_per_mm: 0.01
    youngs_modulus_gpa: 50
    outer_diameter_mm: 1.4789
    inner_diameter_mm: 1.21
    phi_max_mm: 75
  - name: tube3
    length_mm: 100
    curved_length_mm: 50
    curvature_per_mm: 0.01
    youngs_modulus_gpa: 50
    outer_diameter_mm: 1.8398
    inner_diameter_mm: 1.5789
    phi_max_mm: 100
