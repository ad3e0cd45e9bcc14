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
# - Fibre-spacing compression modulus 3e-4 GPa (picture_frame.yaml: 2e-5, with which the
#   sheet stays flat; the card's 1.05e-3 adds 7.9 N at 20 deg where the test measures 4.5 N):
#   the sheet buckles across the fibres at 16-18 deg of frame shear.
# - Shear: the card calibrated on this deck (calibrate_picture_frame_wrinkles.yaml, from the
#   calibrated card of picture_frame_calibrated.yaml), ../materials/t800-3900-2-pft-shear-wrinkles.yaml.
#   afpform run decks/characterization/picture_frame_wrinkles.yaml && afpform post results/picture_frame_wrinkles
include: [picture_frame.yaml, ../materials/t800-3900-2-pft-shear-wrinkles.yaml]
title: Picture frame test (brief test 4), gripping clamps, wrinkles
materials:
  t800_3900_2:
    transverse: {compression_modulus: "3e-4 GPa"}
boundary:
  - {set: edge_br, tie: {tool: bar_br, along: all, grip: "0.02 N/mm"}}
  - {set: edge_bl, tie: {tool: bar_bl, along: all, grip: "0.02 N/mm"}}
  - {set: edge_tr, tie: {tool: bar_tr, along: all, grip: "0.02 N/mm"}}
  - {set: edge_tl, tie: {tool: bar_tl, along: all, grip: "0.02 N/mm"}}
  - {set: edges, fix: [rx, ry]}          # the clamps hold the slope
output:
  frames: {every: 25}
