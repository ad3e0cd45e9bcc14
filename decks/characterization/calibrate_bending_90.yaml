# afpform calibrate decks/characterization/calibrate_bending_90.yaml
# The bending modulus across the fibres such that the Peirce cantilever (bending_90.yaml)
# hangs at 41.5 deg. Writes results/calibrate_bending_90/bending_90.yaml.
deck: bending_90.yaml
out: ../../results/calibrate_bending_90
parameter: {path: materials.t800_3900_2.bending.E2}
target: {scalar: chord_angle, value: 41.5}
tolerance: 2.4e-4            # 0.01 deg of 41.5 (the acceptance is 0.1 deg)
max_iterations: 4
step: 0.02
workers: 2
write: bending_90.yaml
