# afpform calibrate decks/characterization/calibrate_picture_frame.yaml
# The shear modulus G(gamma) of the card (its reference_table of cos(phi), G cos(phi)) corrected
# point-wise until the simulated picture frame (picture_frame.yaml: machine force F_m = dW/dd
# versus head displacement) follows the brief's measured F_m(d) polynomial from 5 to 70 mm.
# The table point at gamma_i is compared at the head displacement d(gamma_i) of the frame
# kinematics and corrected additively by the virtual work of a uniform shear,
# G_i += damping (F_exp - F_sim) / (V tan(gamma_i) dgamma/dd); points past 70 mm (34 deg) take
# the last increment. Writes results/calibrate_picture_frame/shear.yaml, a card that a deck
# includes after the material card; the shipped ../materials/t800-3900-2-pft-shear.yaml is
# that card (with the deck's viscosity, which belongs to it).
# Measured (2 threads, ~2 min a run): 53 % largest error at the 16 table points from the
# measured table, 13.5 % after one correction, 3.2 % after two (converged; 4.7 % at every
# output row from 5 to 70 mm).
deck: picture_frame.yaml
out: ../../results/calibrate_picture_frame
parameter: {table: materials.t800_3900_2.shear.reference_table}
range: [5, 70]
tolerance: 0.05
max_iterations: 10
damping: 0.8
threads: 2
write: shear.yaml
