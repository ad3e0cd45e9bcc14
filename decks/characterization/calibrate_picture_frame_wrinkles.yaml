# afpform calibrate decks/characterization/calibrate_picture_frame_wrinkles.yaml
# G(gamma) calibrated on picture_frame_wrinkles.yaml (gripping clamps, limited fibre-spacing
# compression: the specimen wrinkles), as calibrate_picture_frame.yaml does on the flat
# specimen, starting from the card the deck includes. Writes
# results/calibrate_picture_frame_wrinkles/shear.yaml. The shipped
# ../materials/t800-3900-2-pft-shear-wrinkles.yaml came from it (docs/characterization.md,
# "Wrinkles from a few degrees"): within 7.4 % from 5 to 70 mm, where further corrections no
# longer help (the 70 mm end, past the test's tearing, rises with G at 25-31 deg; 1 thread,
# about 6 min a run).
deck: picture_frame_wrinkles.yaml
out: ../../results/calibrate_picture_frame_wrinkles
parameter: {table: materials.t800_3900_2.shear.reference_table}
range: [5, 70]
tolerance: 0.05
max_iterations: 2
damping: 0.8
threads: 2
write: shear.yaml
