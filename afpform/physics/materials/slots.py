"""Slot numbers of the common part of a material props row (see the package docstring)."""

NPROP = 48
RHO, CWAVE, EHG, G13, G23, DB11, DB22, DB12, DB66, TEXP, KINEM, RUPT, LAW0 = range(13)
# last slot: the factor c_fac the law reports in the undeformed state (0 read as 1), so that
# build-time step estimates (mass scaling, summaries, dt_fixed checks) match the kernel
CFAC0 = NPROP - 1
# hourglass modulus of the displacement pattern along the fibre direction (0: EHG, the same
# in every direction); a UD ply resists its fibre-direction hourglass with the fibre modulus
EHG1 = NPROP - 2

# history slot 0 is the element status for every law
ST_INTACT, ST_SEPARATED, ST_ERODED = 0.0, 1.0, 2.0
# directional stable step of a quad (laws with one stiff direction, the fibre): the step is
# 1 / sqrt(max(X_in, X_out) / rho), X_in = CWAVE cfac S_f + CWIN / lc^2 (+ the membrane
# hourglass), S_f = sum_I (b_I . a)^2 the fibre term's eigenvalue factor (a the current fibre
# direction), X_out = CWOUT kappa (lambda_max(sum_I b_I b_I^T) + 3 A / (A0 A_I)) the transverse
# shear's w and rotation modes (A_I the area of the rotational inertia, State.ai). CWIN: the
# in-plane moduli but the fibre's; CWOUT: max(G13, G23). CWOUT = 0: the altitude estimate
# lc sqrt(rho / (CWAVE cfac)). See docs/model.md, "Directional stable step".
CWIN = NPROP - 3
CWOUT = NPROP - 4
