# The picture frame test (picture_frame.yaml) with clamps that grip, so that the specimen
# wrinkles as in the test and the machine force still follows it:
# - clamps tied as in picture_frame.yaml, but along the fibre only up to a grip of
#   0.02 N/mm of clamped edge (tie grip; not measured in the brief);
# - fibre-spacing compression 3e-2 GPa limited to 6e-6 GPa (compression_limit: the sheet's
#   buckling stress across the fibres over about four 5 mm shells);
# - imperfection 0.25 mm; the shear card calibrated on this deck
#   (../materials/t800-3900-2-pft-shear-wrinkles.yaml, viscosity 4e-3 MPa*s).
# Compared with: the brief's machine force F_m(d) (within 7.4 % from 5 to 70 mm) and the
# test's wrinkles after 2-4 deg of frame shear (here from 5-7 deg).
#   afpform run decks/characterization/picture_frame_wrinkles.yaml && afpform post results/picture_frame_wrinkles
# Why these values: docs/characterization.md, "Picture frame", "Wrinkles with a gripping clamp".
include: [picture_frame.yaml, ../materials/t800-3900-2-pft-shear-wrinkles.yaml]
title: Picture frame test (brief test 4), gripping clamps, wrinkles
materials:
  t800_3900_2:
    transverse: {compression_modulus: "3e-2 GPa", compression_limit: "6e-6 GPa"}
parts:
  specimen:
    mesh:
      imperfection: {amplitude: 0.25, wavelength: 20}
boundary:
  - {set: edge_br, tie: {tool: bar_br, along: all, grip: "0.02 N/mm"}}
  - {set: edge_bl, tie: {tool: bar_bl, along: all, grip: "0.02 N/mm"}}
  - {set: edge_tr, tie: {tool: bar_tr, along: all, grip: "0.02 N/mm"}}
  - {set: edge_tl, tie: {tool: bar_tl, along: all, grip: "0.02 N/mm"}}
  - {set: edges, fix: [rx, ry]}          # the clamps hold the slope
output:
  frames: {every: 25}
