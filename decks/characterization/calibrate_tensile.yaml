# afpform calibrate decks/characterization/calibrate_tensile.yaml
# The transverse stress curve of the card corrected point-wise until the simulated tensile
# test (tensile.yaml: sigma_T = F / (b t) versus eps_ln, localising after the peak) follows
# the brief's target curve. Writes results/calibrate_tensile/transverse.yaml.
deck: tensile.yaml
out: ../../results/calibrate_tensile
parameter: {curve: t800_3900_2_transverse}
tolerance: 0.02
max_iterations: 15
damping: 0.8
write: transverse.yaml
