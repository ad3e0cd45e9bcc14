# T800/3900-2 shear response calibrated on the picture frame with gripping clamps, whose
# specimen wrinkles (picture_frame_wrinkles.yaml):
#   afpform calibrate decks/characterization/calibrate_picture_frame_wrinkles.yaml
# This table is one correction (2026-12-21) of the first correction of a run on the same deck
# with a compression limit of 8e-6 GPa, started from the 2026-12-20 table (itself from the
# flat specimen's t800-3900-2-pft-shear.yaml); calibrated together with the deck's limited
# fibre-spacing compression (3e-2 GPa up to 6e-6 GPa), its 0.25 mm imperfection and the
# shear viscosity of 4e-3 MPa*s below. The machine force then follows the brief's F_m(d)
# within 7.4 % at every output row from 5 to 70 mm (4.8 % to 66 mm). Past 64 mm the test's
# force falls as its specimen tears; G is 0 from 33.8 deg (70 mm) on, and the 70 mm end is
# the viscous stress and the limited compression of the wrinkled sheet
# (docs/characterization.md). Full precision: the wrinkles make the 70 mm end sensitive
# to rounding-level changes of the card (about +-1.5 % of force).
materials:
  t800_3900_2:
    shear:
      viscosity: {model: constant, eta: 4e-3 MPa*s}
      reference_table:
        cos_phi: [0.0, 0.0007070000000000001, 0.001415, 0.001769, 0.002122, 0.00283, 0.003539, 0.00531,
          0.007084, 0.010635, 0.014192, 0.017756, 0.021326, 0.028484, 0.035668, 0.042876, 0.05011, 0.057369,
          0.071961, 0.108879, 0.146421, 0.223382, 0.2628, 0.302843, 0.343511, 0.384803, 0.4267210000000001,
          0.469264, 0.512432, 0.556225, 0.600643, 0.645685]
        G_cos_phi: [0.0, 5.0e-06, 6.000000000000001e-06, 7.0e-06, 7.0e-06, 8.0e-06, 9.0e-06,
          1.0e-05, 1.1e-05, 1.1e-05, 1.2e-05, 1.2e-05, 1.1999999999999999e-05, 1.3e-05,
          1.1184916609969124e-05, 1.1730982159661696e-05, 1.2061200013776795e-05,
          1.2346520738876253e-05, 1.2642250975615873e-05, 1.26808661619563e-05,
          1.2210435391648687e-05, 1.0815990127176866e-05, 9.970484494803932e-06,
          9.145395062443876e-06, 9.116677450326168e-06, 7.7962099455028e-06, 6.532219829091044e-06,
          4.9714274113093415e-06, 1.550717102959192e-06, 0.0, 0.0, 0.0]
