# afpform calibrate decks/characterization/calibrate_bending_0.yaml
# The bending modulus along the fibres such that the Peirce cantilever (bending_0.yaml) hangs
# at the test's 41.5 deg chord angle. Writes results/calibrate_bending_0/bending_0.yaml, a card
# decks can include (materials.t800_3900_2.bending.E1).
deck: bending_0.yaml
out: ../../results/calibrate_bending_0
parameter: {path: materials.t800_3900_2.bending.E1}
target: {scalar: chord_angle, value: 41.5}
tolerance: 2.4e-4            # 0.01 deg of 41.5 (the acceptance is 0.1 deg)
max_iterations: 4
step: 0.02
workers: 2
write: bending_0.yaml
