# The picture frame test (picture_frame.yaml) with clamps that grip, so that the specimen
# wrinkles as in the test and the machine force still follows it (docs/characterization.md,
# "Picture frame", "Wrinkles with a gripping clamp").
# - Clamps: every edge node is tied to its bar as in picture_frame.yaml, but along the ply's
#   fibre only up to a grip of 0.02 N/mm of clamped edge (tie grip); above it the fibre slips
#   through the clamp. A rigid clamp turned every wave into fibre tension (the machine force
#   reached 3.2x the test's at 70 mm); the grip caps that tension. The brief does not measure
#   the grip: 0.02 N/mm is above the shear traction the bars pass along the fibres (about
#   4 N / (sqrt 2 x 200 mm) = 0.014 N/mm) and below the fibre tension of the waves; 0.05
#   gave the same wrinkles and a force up to 14 % higher at 60 mm.
# - Fibre spacing in compression (docs/model.md, afp_ud): the compacted laminate's modulus
#   3e-2 GPa, limited to 6e-6 GPa (compression_limit: sigma2 = sc tanh(Ec2 eps2 / sc)). The
#   limit is the sheet's buckling stress across the fibres at the mesh scale: a clamped
#   strip of the measured bending modulus E_b2 = 7.19e-4 GPa buckles at
#   pi^2 E_b2 t^2 / (3 l^2) = 6e-6 GPa for l = 19 mm, about four 5 mm shells: the mesh
#   cannot form shorter waves, so the sheet carries no more. The stress reaches the limit after
#   about 1.2 deg of frame shear, and the waves the shells can form then grow: +24 % at
#   3.3 deg, twice the imperfection's range at 6.7 deg (the test: wrinkles after 2-4 deg).
#   8e-6 GPa doubled it at 5.0 deg, but left the calibrated force at 70 mm between +9.3 and
#   +11.7 % under rounding-level changes of the card; 6e-6 gives 7.4 %. Without the limit
#   (2026-12-20: Ec2 = 3e-4, linear) the sheet wrinkled from 16-18 deg and its compression
#   carried the force past 64 mm (+29 % at 70).
# - Imperfection 0.25 mm (a quarter of the thickness; picture_frame.yaml: 0.05 mm, with
#   which, and a limit of 2e-5 GPa, the range doubled at 5.0 deg, as with 0.25 mm and
#   1e-5). The brief does not measure the specimen's flatness.
# - Shear: the card calibrated on this deck (calibrate_picture_frame_wrinkles.yaml, from the
#   calibrated card of picture_frame_calibrated.yaml), ../materials/t800-3900-2-pft-shear-wrinkles.yaml,
#   with its viscosity of 4e-3 MPa*s (the flat specimen's 5e-3 left +15 % at 70 mm).
#   afpform run decks/characterization/picture_frame_wrinkles.yaml && afpform post results/picture_frame_wrinkles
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
