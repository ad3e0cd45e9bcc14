# T800/3900-2 shear response calibrated on the picture frame test (brief test 4):
#   afpform calibrate decks/characterization/calibrate_picture_frame.yaml
# (2 corrections from the measured table; the simulated machine force then follows the brief's
# F_m(d) polynomial within 4.7 % from 5 to 70 mm head displacement, 3.2 % at the table points).
# Include it after the material card:
#   include: [../materials/t800-3900-2.yaml, ../materials/t800-3900-2-pft-shear.yaml]
# The table holds (cos phi, G cos phi) [GPa] as the card's reference_table. It was calibrated
# together with the picture-frame deck's shear viscosity (5e-3 MPa*s, below: 30 % of the
# shear stress at the test's rate, 0.08 mm/ms) and fibre-spacing compression modulus
# (2e-5 GPa, which that deck sets): a deck that drops the viscosity gets less shear
# resistance than the test showed (docs/characterization.md, "Picture frame").
# Past 25 deg the table is far above the measured one (1e-9 there): the measured force stays
# at 4.4-2.8 N to 70 mm. Past 34 deg (70 mm), where the specimen tore, G is ~0.
materials:
  t800_3900_2:
    shear:
      viscosity: {model: constant, eta: "5e-3 MPa*s"}
      reference_table:
        cos_phi:   [0, 0.000707, 0.001415, 0.001769, 0.002122, 0.00283, 0.003539, 0.00531, 0.007084, 0.010635, 0.014192, 0.017756, 0.021326, 0.028484, 0.035668, 0.042876, 0.05011, 0.057369, 0.071961, 0.108879, 0.146421, 0.223382, 0.2628, 0.302843, 0.343511, 0.384803, 0.426721, 0.469264, 0.512432, 0.556225, 0.600643, 0.645685]
        G_cos_phi: [0.0000e+00, 5.0000e-06, 6.0000e-06, 7.0000e-06, 7.0000e-06, 8.0000e-06, 9.0000e-06, 1.0000e-05, 1.1000e-05, 1.1000e-05, 1.2000e-05, 1.2000e-05, 1.2000e-05, 1.3000e-05, 1.1136e-05, 1.1475e-05, 1.1808e-05, 1.2271e-05, 1.2594e-05, 1.2798e-05, 1.2336e-05, 1.0931e-05, 1.0083e-05, 9.1668e-06, 8.0465e-06, 6.8929e-06, 5.2809e-06, 3.8855e-06, 2.1285e-06, 2.9912e-08, 3.2221e-08, 3.4562e-08]
