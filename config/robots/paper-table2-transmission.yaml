# CTRGuide robot file: the paper's Table II (SPEC 1.1) with physical transmissions: each tube's
# base angle reaches it through the straight tube between its actuator clamp and the base plane
# (L_t = length - s_end, 100-276 mm here). The default robot until 2026-12-18; kept so that
# earlier results can be repeated (it accepts 5.7 % of uniform samples in the authors' anatomy,
# the default robot ~20 %: docs/model.md). Embedded: a scene names it `robot:
# paper-table2-transmission`.
# Schema: config/robots/README.md. Tubes and sections innermost first; millimetres, units in the
# key names. Rotations are unlimited (continuous rotary stages), so there are no angle limits.
#
# From the paper (Table II), read as SPEC 1.1 says:
#   ZC section, 1 straight tube,  phi_max 12.65 mm,                         stiffness 0.05
#   FC section, 1 curved tube,    kappa 0.05263 /mm, curved length 66.70 mm, stiffness 1
#   VC section, 2 curved tubes,   kappa 0.0522 /mm,  curved length 66.47 mm, stiffness 5 each
#   (curved length = phi_max; stiffness relative to the FC tube; nu = 0.33)
#
# Not in the paper, chosen here (SPEC 1.1 asks for plausible values):
# - Outer/inner diameters 0.8/0.5, 1.4/1.0, 2.0/1.6, 2.5/2.1 mm: the suggested outer diameters
#   with 0.1 mm (0.05 mm for the VC pair) radial clearance between neighbours. Used for
#   collision only; the shape depends on the relative stiffnesses alone.
# - Total lengths (the transmission geometry; L_t = clamp to base plane = length - s_end):
#   every tube's actuator clamp must stay behind the proximal end of the tube around it at
#   every joint value, so that a carriage can grip it. With a 10 mm carriage clearance that
#   needs L_inner - L_outer >= phi_max(inner section) + 10 mm:
#     VC outer  100 mm straight + 66.47 curved         = 166.47 mm
#     VC inner  VC outer + 10 (same carriage, 2 stages) = 176.47 mm
#     FC        VC inner + 66.70 + 10                  = 253.17 mm
#     ZC        FC + 12.65 + 10                        = 275.82 mm
#   Clamps then sit 100-166 / 110-176 / 120-253 / 130-276 mm behind the base plane (fully
#   extended - retracted); at half extension 133 / 143 / 187 / 203 mm, the realistic 100-200 mm
#   of SPEC 1.1. (Shorter inner tubes, e.g. FC 173.17 mm, would put the FC clamp up to 60 mm in
#   front of the VC tubes' proximal ends when extended: not buildable.)
name: paper-table2-transmission
description: "Leibrandt et al., Table II with physical transmissions (L_t = length - s_end)"
poisson_ratio: 0.33
transmission: physical

tubes:
  - name: zc
    length_mm: 275.82
    curved_length_mm: 0
    curvature_per_mm: 0
    relative_bending_stiffness: 0.05
    outer_diameter_mm: 0.8
    inner_diameter_mm: 0.5
  - name: fc
    length_mm: 253.17
    curved_length_mm: 66.70
    curvature_per_mm: 0.05263
    relative_bending_stiffness: 1
    outer_diameter_mm: 1.4
    inner_diameter_mm: 1.0
  - name: vc_inner
    length_mm: 176.47
    curved_length_mm: 66.47
    curvature_per_mm: 0.0522
    relative_bending_stiffness: 5
    outer_diameter_mm: 2.0
    inner_diameter_mm: 1.6
  - name: vc_outer
    length_mm: 166.47
    curved_length_mm: 66.47
    curvature_per_mm: 0.0522
    relative_bending_stiffness: 5
    outer_diameter_mm: 2.5
    inner_diameter_mm: 2.1

sections:
  - kind: ZC
    tubes: [zc]
    phi_max_mm: 12.65
  - kind: FC
    tubes: [fc]
    phi_max_mm: 66.70
  - kind: VC
    tubes: [vc_inner, vc_outer]
    phi_max_mm: 66.47
