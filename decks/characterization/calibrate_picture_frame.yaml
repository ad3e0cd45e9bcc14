# afpform calibrate decks/characterization/calibrate_picture_frame.yaml
# The shear modulus G(gamma) of the card (its reference_table of cos(phi), G cos(phi)) corrected
# point-wise until the simulated picture frame (picture_frame.yaml: machine force F_m = dW/dd
# versus head displacement) follows the brief's measured F_m(d) polynomial from 5 to 70 mm.
# The table point at gamma_i is compared at the head displacement d(gamma_i) of the frame
# kinematics and corrected additively by the virtual work of a uniform shear,
# G_i += damping (F_exp - F_sim) / (V tan(gamma_i) dgamma/dd); points past 70 mm (34 deg) take
# the last increment. Writes results/calibrate_picture_frame/shear.yaml, a card that a deck
# includes after the material card.
deck: picture_frame.yaml
out: ../../results/calibrate_picture_frame
parameter: {table: materials.t800_3900_2.shear.reference_table}
range: [5, 70]
tolerance: 0.05
max_iterations: 6
damping: 0.8
write: shear.yaml
