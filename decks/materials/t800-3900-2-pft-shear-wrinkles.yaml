# T800/3900-2 shear response calibrated on the picture frame with gripping clamps, whose
# specimen wrinkles (picture_frame_wrinkles.yaml):
#   afpform calibrate decks/characterization/calibrate_picture_frame_wrinkles.yaml
# started from t800-3900-2-pft-shear.yaml (the flat specimen's card). This table is the
# calibration's iterate after two corrections (iter02, 2026-12-20): the machine force then
# follows the brief's F_m(d) within 6.7 % from 5 to 64 mm, 10 % to 66 mm and 29 % at 70 mm.
# Past 64 mm the wrinkled sheet's fibre-spacing compression (3e-4 GPa), not G (already ~0 past
# 34 deg), carries the force, while the test's falls as the specimen tears; the corrections
# could not bring those points in (42.5, 39.7, 29.2 % largest error at the 16 table points),
# and the run was stopped there. Calibrated together with the deck's shear viscosity
# (5e-3 MPa*s, below), compression modulus and grip.
materials:
  t800_3900_2:
    shear:
      viscosity: {model: constant, eta: 5e-3 MPa*s}
      reference_table:
        cos_phi: [0.0, 0.0007070000000000001, 0.001415, 0.001769, 0.002122, 0.00283, 0.003539, 0.00531,
          0.007084, 0.010635, 0.014192, 0.017756, 0.021326, 0.028484, 0.035668, 0.042876, 0.05011, 0.057369,
          0.071961, 0.108879, 0.146421, 0.223382, 0.2628, 0.302843, 0.343511, 0.384803, 0.4267210000000001,
          0.469264, 0.512432, 0.556225, 0.600643, 0.645685]
        G_cos_phi: [0.0, 5.0e-06, 6.0e-06, 7.0e-06, 7.0e-06, 8.0e-06, 9.0e-06, 1.0e-05, 1.1e-05, 1.1e-05,
          1.2e-05, 1.2e-05, 1.2e-05, 1.3e-05, 1.0788e-05, 1.1377e-05, 1.1772e-05, 1.2105e-05, 1.2468e-05,
          1.2539e-05, 1.1857e-05, 9.3076e-06, 7.5007e-06, 6.9675e-06, 7.5707e-06, 6.5194e-06, 5.1548e-06,
          3.3778e-06, 5.9928e-07, 0.0, 0.0, 0.0]
