# afpform calibrate decks/characterization/calibrate_picture_frame_wrinkles.yaml
# G(gamma) calibrated on picture_frame_wrinkles.yaml (gripping clamps, the specimen
# wrinkles), as calibrate_picture_frame.yaml does on the flat specimen, starting from the
# flat specimen's calibrated card (the deck includes it). Writes
# results/calibrate_picture_frame_wrinkles/shear.yaml. It does not converge to 5 %: the
# points past 64 mm stay high (42.5, 39.7, 29.2 % after 0, 1, 2 corrections; 2 threads,
# about 5 min a run), where the wrinkled sheet's compression, not G, carries the force. The
# shipped ../materials/t800-3900-2-pft-shear-wrinkles.yaml is the table of iteration 2 (run
# stopped there): within 6.7 % from 5 to 64 mm.
deck: picture_frame_wrinkles.yaml
out: ../../results/calibrate_picture_frame_wrinkles
parameter: {table: materials.t800_3900_2.shear.reference_table}
range: [5, 70]
tolerance: 0.05
max_iterations: 6
damping: 0.8
threads: 2
write: shear.yaml
