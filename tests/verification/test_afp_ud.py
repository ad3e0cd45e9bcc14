"""AFP ply law afp_ud against the input curves, analytic kinematics and the power balance."""

import numpy as np
import pytest

from afpform.model.build import add_constraints, shell_model
from afpform.model.mesh import plate_mesh
from afpform.physics.materials import afp_ud
from afpform.physics.shell_bt import shell_forces
from afpform.solver.bundles import shell_force_args
from afpform.solver.fields import forming_fields
from afpform.solver.integrator import Integrator
from afpform.solver.state import init_state
from tests.helpers import diamond_strip, set_damping

# the brief's measured card (T800/3900-2, 65.5 degC), GPa
E2_EPS = [0.0, 0.02, 0.04, 0.06, 0.08, 0.10, 0.15, 0.20, 0.30]
E2_SIG = [0.0, 2.1e-5, 3.1e-5, 3.7e-5, 3.8e-5, 3.7e-5, 3.1e-5, 2.7e-5, 2.5e-5]
COS_PHI = [0, 0.000707, 0.001415, 0.001769, 0.002122, 0.00283, 0.003539, 0.00531, 0.007084,
           0.010635, 0.014192, 0.017756, 0.021326, 0.028484, 0.035668, 0.042876, 0.05011,
           0.057369, 0.071961, 0.108879, 0.146421, 0.223382, 0.2628, 0.302843, 0.343511,
           0.384803, 0.426721, 0.469264, 0.512432, 0.556225, 0.600643, 0.645685]
G_COS_PHI = [0, 5.0e-6, 6.0e-6, 7.0e-6, 7.0e-6, 8.0e-6, 9.0e-6, 1.0e-5, 1.1e-5, 1.1e-5, 1.2e-5,
             1.2e-5, 1.2e-5, 1.3e-5, 1.4e-5, 1.4e-5, 1.4e-5, 1.5e-5, 1.5e-5, 1.5e-5, 1.4e-5,
             1.3e-5, 1.1e-5, 9.0e-6, 6.0e-6, 4.0e-6, 1.0e-9, 1.0e-9, 1.0e-9, 1.0e-9, 1.0e-9, 1.0e-9]


def afp_card(**over):
    card = {
        "type": "afp_ud", "density": 1.193e-6, "kinematics": "ud", "coupled": False,
        "rupture_strain": 0.10, "transverse_shear_factor": 1.0,
        "fibre": {"E1": 20.0, "curve": None, "compression_modulus": 0.2},
        "transverse": {"curve": {"x": E2_EPS, "y": E2_SIG}, "scale": 1.0, "compression_modulus": None},
        "shear": {"curve": None, "reference_table": {"cos_phi": COS_PHI, "G_cos_phi": G_COS_PHI},
                  "bilinear": None, "scale": 2.0, "poisson": 0.3,
                  "viscosity": {"model": "none"}},
        "bending": {"E1": 1.727, "E2": 7.19e-4, "B1": None, "B2": None, "G12": None, "nu12": 0.0},
        "separation": {"mode": "none", "strain": 0.3},
    }
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(card.get(k), dict):
            card[k] = {**card[k], **v}
        else:
            card[k] = v
    return card


def _square(card, fibre_deg=0.0, t=0.23):
    m = plate_mesh((1.0, 1.0), elements=(1, 1))
    b = np.radians(fibre_deg)
    model = shell_model(m.x, m.conn, card, t, fibre_dir=(np.cos(b), np.sin(b), 0.0))
    return model, m.x.copy(), init_state(model)


def _apply(model, s, x0, F2, dt=1e-3):
    """Set x = F x0 (in plane) and evaluate the element; returns the element-frame N (3,)."""
    s.x[:, :2] = x0[:, :2] @ np.asarray(F2).T
    s.x[:, 2] = 0.0
    shell_forces(*shell_force_args(model, s, dt))
    return s.Nm[0].copy()


def test_transverse_tension_single_element_follows_curve_and_softening():
    model, x0, s = _square(afp_card(), fibre_deg=0.0)
    eps = np.linspace(0.0, 0.3, 121)[1:]
    sig = []
    for e in eps:
        _apply(model, s, x0, [[1.0, 0.0], [0.0, np.exp(e)]])
        sig.append(s.Nm[0, 1] / s.thick[0])          # Cauchy sigma_22
        assert s.thick[0] == pytest.approx(0.23 * np.exp(-e), rel=1e-12)   # t = t0 l0 / l
    ref = np.interp(eps, E2_EPS, E2_SIG)
    sig = np.array(sig)
    # the element reproduces the input curve to round-off, peak and softening included
    assert np.abs(sig / ref - 1).max() < 1e-9
    # unloading from past the peak follows the damaged secant, not the curve
    _apply(model, s, x0, [[1.0, 0.0], [0.0, np.exp(0.1)]])
    assert s.Nm[0, 1] / s.thick[0] == pytest.approx(np.interp(0.3, E2_EPS, E2_SIG) * 0.1 / 0.3, rel=1e-6)


def test_fibre_tension_and_compression_moduli():
    model, x0, s = _square(afp_card(), fibre_deg=30.0)
    b = np.radians(30.0)
    a = np.array([np.cos(b), np.sin(b)])
    n = np.array([-np.sin(b), np.cos(b)])
    for lam, E in ((1.002, 20.0), (0.998, 0.2)):
        F = lam * np.outer(a, a) + np.outer(n, n)          # stretch along the fibres only
        _apply(model, s, x0, F)
        h = s.hist[0]
        assert h[afp_ud.H_S1] == pytest.approx(E * np.log(lam), rel=5e-3)
        assert abs(h[afp_ud.H_S2]) < 1e-12 and abs(h[afp_ud.H_TAU]) < 1e-12


def test_fibre_stress_through_the_tension_compression_band_and_signed_shear_angle():
    """The fibre's smooth kink, s1 = (Ec1 + (E1 - Ec1) (1 + tanh(e1 / band)) / 2) e1, evaluated
    here with numpy's tanh (the kernel uses the logistic form), and the shear angle of a slide
    either way along the fibres against atan2 (the kernel takes atan of the tangent)."""
    card = afp_card()
    model, x0, s = _square(card, fibre_deg=30.0)
    b = np.radians(30.0)
    a = np.array([np.cos(b), np.sin(b)])
    n = np.array([-np.sin(b), np.cos(b)])
    band = afp_ud.E1_BAND
    for e1 in np.linspace(-6.0, 6.0, 25) * band:
        _apply(model, s, x0, np.exp(e1) * np.outer(a, a) + np.outer(n, n))
        ref = (0.2 + (20.0 - 0.2) * 0.5 * (1.0 + np.tanh(e1 / band))) * e1
        assert s.hist[0, afp_ud.H_S1] == pytest.approx(ref, rel=1e-11, abs=1e-18)
    model, x0, s = _square(card, fibre_deg=0.0)
    for g in np.radians([-75.0, -30.0, -1e-4, 0.0, 2.0, 60.0, 85.0]):
        _apply(model, s, x0, np.array([[1.0, np.tan(g)], [0.0, 1.0]]))
        assert s.hist[0, afp_ud.H_GAM] == pytest.approx(np.arctan2(np.tan(g), 1.0), abs=1e-12)


@pytest.mark.parametrize("limit", [None, 2e-5])
def test_transverse_compression_modulus_and_limit(limit):
    """Transverse compression of one element (fibres along x, spacing closed by exp(eps2)):
    sigma2 = Ec2 eps2, or with a compression limit sc the closed form sc tanh(Ec2 eps2 / sc);
    the law is a function of the strain alone, so the work of a load-unload cycle is zero."""
    Ec2 = 1e-2
    model, x0, s = _square(afp_card(transverse={"compression_modulus": Ec2,
                                                "compression_limit": limit}))
    eps = np.concatenate([np.linspace(0.0, -0.3, 301), np.linspace(-0.3, 0.0, 301)[1:]])
    sig = []
    for e in eps:
        _apply(model, s, x0, [[1.0, 0.0], [0.0, np.exp(e)]])
        sig.append(s.hist[0, afp_ud.H_S2])
    sig = np.array(sig)
    ref = Ec2 * eps if limit is None else limit * np.tanh(Ec2 * eps / limit)
    far = eps < -0.01        # past the smoothed tension/compression joint (E2_BAND = 1e-3)
    assert np.abs(sig[far] - ref[far]).max() < 1e-9 * np.abs(ref[far]).max()
    if limit is not None:
        assert np.abs(sig).max() <= limit
    work = np.sum(0.5 * (sig[1:] + sig[:-1]) * np.diff(eps))
    assert abs(work) < 1e-12 * np.abs(sig).max()


def _power_tau(model, s, x0, Fs, gam, dt=1e-3):
    """Shear stress from the power balance sigma : d / (d gamma / dt) along a path of F."""
    out = []
    for k in range(1, len(Fs) - 1):
        _apply(model, s, x0, Fs[k], dt)
        # Cauchy stress in global x-y from the element frame (single flat element)
        from afpform.physics.shell_bt import reference_frame_data
        _, _, _, e1, e2, _ = reference_frame_data(s.x, model.conn)
        R = np.stack([e1[0, :2], e2[0, :2]], axis=1)
        N = np.array([[s.Nm[0, 0], s.Nm[0, 2]], [s.Nm[0, 2], s.Nm[0, 1]]])
        sig = R @ N @ R.T / s.thick[0]
        Fd = (np.asarray(Fs[k + 1]) - np.asarray(Fs[k - 1])) / (2 * dt)
        L = Fd @ np.linalg.inv(Fs[k])
        d = 0.5 * (L + L.T)
        gd = (gam[k + 1] - gam[k - 1]) / (2 * dt)
        out.append(np.sum(sig * d) / gd)
    return np.array(out)


def _tau_ref(gam):
    gdeg, G = afp_ud.reference_table_to_G(COS_PHI, G_COS_PHI)
    return 2.0 * np.interp(gam, np.radians(gdeg), G) * np.tan(gam)


def test_simple_shear_ud_to_60_degrees_follows_G_tan_gamma():
    """Slide along the fibres (x) at fixed spacing: the work-conjugate shear stress
    sigma : d / (d gamma/dt) is G tan(gamma); the Cauchy shear is that times cos^2."""
    model, x0, s = _square(afp_card(), fibre_deg=0.0)
    gam = np.radians(np.linspace(0.0, 60.0, 241))
    Fs = [np.array([[1.0, np.tan(g)], [0.0, 1.0]]) for g in gam]
    tau = _power_tau(model, s, x0, Fs, gam)
    ref = _tau_ref(gam[1:-1])
    ok = ref > 1e-7
    assert np.abs(tau[ok] / ref[ok] - 1).max() < 0.01
    assert np.abs(tau - ref).max() < 0.01 * np.abs(ref).max()
    for k in (40, 120, 239):
        _apply(model, s, x0, Fs[k])
        f = forming_fields(model, s)
        assert f["shear_angle"][0] == pytest.approx(np.degrees(gam[k]), abs=1e-9)
        assert f["stress_fibre"][0, 2] == pytest.approx(_tau_ref(gam[k]) * np.cos(gam[k]) ** 2, rel=1e-9)


def test_ud_under_picture_frame_kinematics_does_shear_work_tau_dgamma():
    """In the picture frame the tows converge (spacing cos gamma): the power of the UD stress
    per volume is tau * dgamma/dt, the relation the frame's force analysis uses."""
    card = afp_card(transverse={"compression_modulus": 1e-12})
    model, x0, s = _square(card, fibre_deg=0.0)
    gam = np.radians(np.linspace(0.0, 60.0, 241))
    # fibres stay along x; the tied frame turns the other edge by gamma
    Fs = [np.array([[1.0, np.sin(g)], [0.0, np.cos(g)]]) for g in gam]
    tau = _power_tau(model, s, x0, Fs, gam)
    ref = _tau_ref(gam[1:-1])
    ok = ref > 1e-7
    assert np.abs(tau[ok] / ref[ok] - 1).max() < 0.01


def test_pure_shear_fabric_to_60_degrees_follows_G_tan_gamma_and_convects_both_yarns():
    model, x0, s = _square(afp_card(kinematics="fabric"), fibre_deg=0.0)
    gam = np.radians(np.linspace(0.0, 60.0, 241))
    # picture-frame kinematics: each yarn family turns by gamma/2 towards the other
    Fs = [np.array([[np.cos(g / 2), np.sin(g / 2)], [np.sin(g / 2), np.cos(g / 2)]]) for g in gam]
    tau = _power_tau(model, s, x0, Fs, gam)
    ref = _tau_ref(gam[1:-1])
    ok = ref > 1e-7
    assert np.abs(tau[ok] / ref[ok] - 1).max() < 0.01
    # thickness by volume conservation, t = t0 / cos(gamma)
    _apply(model, s, x0, Fs[-1])
    assert s.thick[0] == pytest.approx(0.23 / np.cos(np.radians(60.0)), rel=1e-12)
    f = forming_fields(model, s)
    g = np.radians(60.0)
    a_ref = np.array([np.cos(g / 2), np.sin(g / 2), 0.0])
    b_ref = np.array([np.sin(g / 2), np.cos(g / 2), 0.0])
    assert np.degrees(np.arccos(np.clip(f["fibre1"][0] @ a_ref, -1, 1))) < 0.1
    assert np.degrees(np.arccos(np.clip(f["fibre2"][0] @ b_ref, -1, 1))) < 0.1
    assert f["shear_angle"][0] == pytest.approx(60.0, abs=1e-9)


def test_ud_fibre_direction_convects_under_general_deformation():
    model, x0, s = _square(afp_card(), fibre_deg=30.0)
    F = np.array([[1.1, 0.35], [-0.05, 0.95]])
    _apply(model, s, x0, F)
    f = forming_fields(model, s)
    a0 = np.array([np.cos(np.radians(30)), np.sin(np.radians(30))])
    a = F @ a0
    a /= np.linalg.norm(a)
    ang = np.degrees(np.arccos(np.clip(f["fibre1"][0, :2] @ a, -1, 1)))
    assert ang < 0.1
    assert abs(f["fibre2"][0, :2] @ a) < 1e-12                  # direction 2 perpendicular (ud)
    assert f["eps1"][0] == pytest.approx(np.log(np.linalg.norm(F @ a0)), rel=1e-12)


def test_rotation_after_straining_keeps_fibre_frame_stresses():
    model, x0, s = _square(afp_card(), fibre_deg=20.0)
    F = np.array([[1.01, 0.3], [0.02, 1.06]])
    _apply(model, s, x0, F)
    h0 = s.hist[0].copy()
    f0 = forming_fields(model, s)
    ax = np.array([1.0, 2.0, 0.5]) / np.linalg.norm([1.0, 2.0, 0.5])
    K = np.array([[0, -ax[2], ax[1]], [ax[2], 0, -ax[0]], [-ax[1], ax[0], 0]])
    R = np.eye(3) + K + K @ K            # 90 degrees
    s.x[:] = s.x @ R.T
    shell_forces(*shell_force_args(model, s, 1e-3))
    for k in (afp_ud.H_S1, afp_ud.H_S2, afp_ud.H_TAU, afp_ud.H_GAM, afp_ud.H_E1, afp_ud.H_E2):
        assert s.hist[0, k] == pytest.approx(h0[k], rel=1e-10, abs=1e-16)
    f1 = forming_fields(model, s)
    assert np.abs(f1["fibre1"][0] - R @ f0["fibre1"][0]).max() < 1e-12


def test_reference_table_import_matches_hand_evaluation():
    gdeg, G = afp_ud.reference_table_to_G(COS_PHI, G_COS_PHI)
    model, x0, s = _square(afp_card(shear={"scale": 1.0}), fibre_deg=0.0)
    for i in (3, 10, 20, 25):
        # by hand: gamma = asin(cos phi), tau = G tan(gamma) = (G cos phi / cos phi) tan(gamma)
        g = np.arcsin(COS_PHI[i])
        tau_hand = G_COS_PHI[i] / COS_PHI[i] * np.tan(g)
        _apply(model, s, x0, [[1.0, np.tan(g)], [0.0, 1.0]])
        assert s.hist[0, afp_ud.H_TAU] == pytest.approx(tau_hand, rel=1e-9)
        assert gdeg[i] == pytest.approx(np.degrees(g), rel=1e-12)


def test_maxwell_viscous_shear_approaches_eta_rate_with_its_time_constant():
    eta, Gv = 1e-3, 1e-2          # GPa ms, GPa -> time constant 0.1 ms
    card = afp_card(shear={"bilinear": {"G": 1e-12, "G_lock": 1e-12, "gamma_lock": 80.0},
                           "reference_table": None, "scale": 1.0,
                           "viscosity": {"model": "constant", "eta": eta, "modulus": Gv}})
    model, x0, s = _square(card, fibre_deg=0.0)
    rate, dt = 0.05, 1e-3         # rad/ms
    times, taus = [], []
    for k in range(1, 800):
        g = rate * k * dt
        _apply(model, s, x0, [[1.0, np.tan(g)], [0.0, 1.0]], dt)
        times.append(k * dt)
        taus.append(s.hist[0, afp_ud.H_TAUV])
    times, taus = np.array(times), np.array(taus)
    ref = eta * rate * (1 - np.exp(-times / (eta / Gv)))
    assert np.abs(taus - ref).max() < 0.01 * eta * rate


def _afp_strip(mesh, load=8.0, spread=1.0):
    """Self-weight cantilever of AFP tape (fibres along x, soft fibres for a fast test); with
    spread > 1 the tows start spread apart across the fibres to that many times their width
    (the transverse curve scaled to nothing, so that they stay so)."""
    x, conn = mesh
    L, t, rho, g = 100.0, 1.0, 1.193e-6, 9.81e-3
    Eb1 = 12 * L ** 3 * rho * g * t / (load * t ** 3)      # L^3 w / B = load
    card = afp_card(density=rho, fibre={"E1": 0.05, "compression_modulus": 0.05},
                    bending={"E1": Eb1, "E2": Eb1 / 100},
                    **({"transverse": {"scale": 1e-6}} if spread != 1.0 else {}))
    omega1 = 3.516 * np.sqrt(g / (8 * L))
    T1 = 2 * np.pi / omega1
    model = shell_model(x, conn, card, t, curves=[([0.0, 3 * T1, 1e9], [0.0, 1.0, 1.0])])
    root = np.flatnonzero(np.isclose(x[:, 0], 0))
    tip = np.flatnonzero(np.isclose(x[:, 0], L))
    add_constraints(model, root, ["ux", "uy", "uz", "rx", "ry", "rz"], group="root")
    model.grav = np.array([0.0, 0.0, -g])
    model.grav_curve = 0
    set_damping(model, 1.6 * omega1)
    it = Integrator(model)
    it.state.x[:, 1] *= spread
    it.advance(5 * T1)
    return it.state.x[tip].mean(axis=0)


def test_bending_does_not_depend_on_mesh_orientation():
    along = plate_mesh((100.0, 10.0), elements=(40, 4))
    tip_a = _afp_strip((along.x, along.conn))
    tip_d = _afp_strip(diamond_strip(20, 2, 2.5))              # element edges at +-45 degrees
    da, dd = 0.0 - tip_a[2], 0.0 - tip_d[2]
    assert abs(dd / da - 1) < 0.05, (da, dd)
    assert abs(tip_d[0] - tip_a[0]) / 100.0 < 0.05
    # and both agree with the elastica (scipy BVP) within 2 % of the length
    from tests.verification.test_shell import _elastica_tip
    xr, zr = _elastica_tip(8.0)
    for tip in (tip_a, tip_d):
        assert abs(tip[0] / 100 - xr) < 0.02 and abs(tip[2] / 100 - zr) < 0.02


def test_spread_tows_bend_as_the_tows_do():
    """A tape whose tows are spread to 3x its width (the hemisphere's pole spreads them up to
    18x) is still the same tows: its self-weight cantilever must sag as the tape does, to the
    elastica (scipy BVP) within 2 % of the length. The element's out-of-plane stiffness is
    therefore the tows' times their coverage A0 / A (physics.shell_bt); with t0 over the whole
    spread area it was 3x too stiff (the tip at z = -0.31 L against the elastica's -0.64 L)."""
    from tests.verification.test_shell import _elastica_tip
    m = plate_mesh((100.0, 10.0), elements=(40, 4))
    tip = _afp_strip((m.x, m.conn), spread=3.0)
    xr, zr = _elastica_tip(8.0)
    assert abs(tip[0] / 100 - xr) < 0.02 and abs(tip[2] / 100 - zr) < 0.02, (tip, xr, zr)


def test_transverse_tension_strip_10x6_follows_curve(capsys):
    """The brief's tensile test in small: pull across the fibres in displacement, sigma_T =
    F / (b t) with t = t0 l0 / l against eps_ln = ln(l / l0); report localisation."""
    L, b, t0 = 30.0, 18.0, 0.23
    m = plate_mesh((L, b), elements=(10, 6))
    card = afp_card()
    # 0.021 mm/ms (a tenth of the brief's test speed): the matrix is so soft (c2 ~ 30 mm/ms)
    # that inertia and damping of the moving strip would otherwise show in the force
    v, tr = 0.021, 10.0                                  # mm/ms, velocity ramp-in time
    d_end = L * (np.exp(0.3) - 1)
    t_end = d_end / v + tr / 2
    curve = ([0.0, tr, t_end], [0.0, v * tr / 2, d_end])   # displacement: smooth start
    model = shell_model(m.x, m.conn, card, t0, fibre_dir=(0.0, 1.0, 0.0), curves=[curve])
    x = m.x
    bottom = np.flatnonzero(np.isclose(x[:, 0], 0))
    top = np.flatnonzero(np.isclose(x[:, 0], L))
    add_constraints(model, bottom, ["ux", "uy", "uz", "rx", "ry", "rz"], group="bottom")
    add_constraints(model, top, ["uy", "uz", "rx", "ry", "rz"], group="top")
    add_constraints(model, top, ["ux"], kind="displacement", curve=0, scale=1.0, group="top")
    set_damping(model, 0.3)
    it = Integrator(model)
    eps_sim, sig_sim, eps_loc, sig_loc = [], [], [], []
    for tt in np.linspace(tr, t_end, 600):
        it.advance(tt)
        d = it.state.x[top, 0].mean() - L
        lam = (L + d) / L
        F = -it.reactions()["bottom"][0]
        eps_sim.append(np.log(lam))
        sig_sim.append(F / (b * t0 / lam))
        # the most strained element row: the same force over its own thickness
        e2 = forming_fields(model, it.state)["eps2"].max()
        eps_loc.append(e2)
        sig_loc.append(F / (b * t0 * np.exp(-e2)))
    eps_sim, sig_sim = np.array(eps_sim), np.array(sig_sim)
    eps_loc, sig_loc = np.array(eps_loc), np.array(sig_loc)
    ref = np.interp(eps_sim, E2_EPS, E2_SIG)
    up = (eps_sim > 0.01) & (eps_loc <= 0.08)           # every row still before the peak
    err_up = np.abs(sig_sim[up] / ref[up] - 1).max()
    eps2 = forming_fields(model, it.state)["eps2"].reshape(6, 10)
    row = int(np.argmax(eps2.mean(axis=0)))
    snap = np.flatnonzero(eps_loc > 0.09)[0]
    with capsys.disabled():
        print(f"\n  strip 10x6: error to the peak {100 * err_up:.2f} % ({int(up.sum())} points); past the"
              f" peak the strain localises in element row {row} of 0..9 (0 at the clamp) and snaps"
              f" from eps2 {eps_loc[snap - 1]:.3f} to {eps_loc[snap]:.3f} within one output interval"
              f" (global eps_ln {eps_sim[snap]:.4f}); at the end eps2 = {eps2[:, row].mean():.3f} there,"
              f" <= {np.delete(eps2, row, axis=1).max():.3f} elsewhere")
    assert up.sum() > 100 and err_up < 0.01
    # one row carries the rupture, the others unload along their secant
    assert np.delete(eps2, row, axis=1).max() < 0.08 < 0.3 < eps2[:, row].min()


@pytest.mark.parametrize("mode", ["zero_transverse", "erode"])
def test_tow_separation_flags_and_releases_the_element(mode):
    card = afp_card(separation={"mode": mode, "strain": 0.12})
    model, x0, s = _square(card, fibre_deg=0.0)
    _apply(model, s, x0, [[1.0, 0.0], [0.0, np.exp(0.119)]])
    assert s.hist[0, 0] == 0 and s.Nm[0, 1] > 0
    _apply(model, s, x0, [[1.0, 0.0], [0.0, np.exp(0.121)]])   # just past the separation strain
    f = forming_fields(model, s)
    assert f["status"][0] == (1 if mode == "zero_transverse" else 2)
    assert abs(s.Nm[0, 1]) < 1e-15                              # released at once
    assert f["rupture"][0] == 1                                 # eps2 > rupture strain 0.10
    if mode == "zero_transverse":
        # no transverse tension any more, but compression and fibres still carry load
        _apply(model, s, x0, [[1.002, 0.0], [0.0, np.exp(-0.01)]])
        assert s.hist[0, afp_ud.H_S2] < 0 and s.hist[0, afp_ud.H_S1] > 0
    else:
        shell_forces(*shell_force_args(model, s, 1e-3))
        assert np.abs(s.fe).max() == 0.0 and np.isinf(s.dte[0])


@pytest.mark.parametrize("factor", [1.0, 0.3])
def test_step_holds_when_the_fibre_modulus_is_near_the_transverse_shear(factor):
    """A free ply of soft fibres (E1 = 1 GPa, as a user lowers it for a longer step) whose
    transverse shear G13 = factor E_b1 / 2 is close to E1, kicked with random velocities (every
    mode excited): at the reported step the energy is conserved. With the step taken from the
    in-plane moduli alone this ply, factor 1, ended the 3000 steps with 5.6 J of energy error
    (the 5 mm hemisphere inverted an element at step 154); factor 0.3 is the control."""
    m = plate_mesh((40.0, 40.0), elements=(8, 8))
    card = afp_card(fibre={"E1": 1.0, "compression_modulus": 0.25},
                    transverse_shear_factor=factor)
    model = shell_model(m.x, m.conn, card, 0.23)
    it = Integrator(model)
    rng = np.random.default_rng(11)
    it.state.v[:] = rng.normal(0.0, 0.01, it.state.v.shape)
    it.state.w[:] = rng.normal(0.0, 0.01, it.state.w.shape)
    e0 = 0.5 * (np.sum(model.mass[:, None] * it.state.v ** 2)
                + np.sum(model.inertia[:, None] * it.state.w ** 2))
    it.advance(1e9, 3000)
    e = it.energies()
    assert abs(e["error"]) < 1e-3, e
    assert e["kinetic"] + e["internal"] + e["hourglass"] < 1.01 * e0, (e, e0)


@pytest.mark.parametrize("spread", [3.0, 5.0])
def test_a_spread_ply_stays_stable_as_its_rotational_inertia_follows_its_area(spread):
    """A UD plate (10 x 10 mm, 1 mm shells, a transverse curve scaled to nothing) whose tows
    are spread apart to 3x and 5x their width at the start, kicked with random out-of-plane
    and rotational velocities: its transverse-shear rotation mode stiffens with the area
    (kappa G t0 A), so the inertias follow the area (mass_scaling.follow_area) and the run
    keeps its energy at dt_scale 0.9. Before, with the inertias of the reference area and the
    altitude estimate, the 3x plate ran away to 128 J from 1.6e-11 J within 3000 steps (it
    held at dt_scale 0.6)."""
    m = plate_mesh((10.0, 10.0), elements=(10, 10))
    card = afp_card(fibre={"E1": 2.5, "compression_modulus": 0.25}, transverse={"scale": 1e-6})
    model = shell_model(m.x, m.conn, card, 0.23)
    it = Integrator(model, dt_scale=0.9)
    it.state.x[:, 1] *= spread
    rng = np.random.default_rng(11)
    it.state.v[:, 2] = rng.normal(0.0, 0.001, len(m.x))
    it.state.w[:] = rng.normal(0.0, 0.001, it.state.w.shape)
    e0 = 0.5 * (np.sum(model.mass[:, None] * it.state.v ** 2)
                + np.sum(model.inertia[:, None] * it.state.w ** 2))
    it.advance(1e9, 3000)
    e = it.energies()
    assert e["kinetic"] + e["internal"] + e["hourglass"] < 1.01 * e0, (e, e0)
    # every element's inertia share follows its area, A = spread A0 (to the thickness law)
    np.testing.assert_allclose(it.state.ai, spread * model.eref[:, 8], rtol=1e-3)
    a0 = model.eref[0, 8]
    interior = np.flatnonzero((m.x[:, 0] > 0.5) & (m.x[:, 0] < 9.5) & (m.x[:, 1] > 0.5)
                              & (m.x[:, 1] < 9.5))
    np.testing.assert_allclose(it.state.inertia[interior],
                               model.mass[interior] * (spread * a0 / 8.0 + 0.23 ** 2 / 12.0),
                               rtol=1e-3)


def _critical_step(model, s, x, dt=1e-3, eps=1e-7):
    """2 / omega_max of one element at positions x: its tangent stiffness by finite
    differences of the internal forces (membrane: positions moved by eps; bending, transverse
    shear and hourglass, which are rate forms, from unit nodal velocities over dt), with the
    model's lumped masses and rotational inertias."""
    n = len(x)

    def forces(xx, v=None, w=None):
        s.x[:] = xx
        s.v[:] = 0.0 if v is None else v
        s.w[:] = 0.0 if w is None else w
        for a in (s.mom, s.qs, s.hgq):
            a[:] = 0.0
        s.hist[:] = 0.0
        shell_forces(*shell_force_args(model, s, dt))
        f = np.zeros((n, 6))
        for a, node in enumerate(model.conn[0]):
            f[node] += s.fe[0, a]
        return f.ravel()

    f0 = forces(x)
    K = np.zeros((6 * n, 6 * n))
    for j in range(6 * n):
        node, d = divmod(j, 6)
        u = np.zeros((n, 3))
        u[node, d % 3] = 1.0
        if d < 3:
            xp = x.copy()
            xp[node, d] += eps
            K[:, j] += (forces(xp) - f0) / eps
            K[:, j] += (forces(x, v=u) - f0) / dt
        else:
            K[:, j] += (forces(x, w=u) - f0) / dt
    K = 0.5 * (K + K.T)
    m = np.repeat(np.c_[np.repeat(model.mass[:, None], 3, 1),
                        np.repeat(model.inertia[:, None], 3, 1)], 1, 0).ravel()
    h = 1.0 / np.sqrt(m)
    omega2 = np.linalg.eigvalsh(h[:, None] * K * h[None, :]).max()
    forces(x)                                   # leave the state at x (its dte)
    return 2.0 / np.sqrt(omega2)


# (F11, F12, F22) of x = F x0, fibres along x: tows sheared along the fibres, spread apart and
# pressed together across them, both at once
PLY_STATES = {"square": (1.0, 0.0, 1.0), "shear_40": (1.0, np.tan(np.radians(40.0)), 1.0),
              "shear_63": (1.0, np.tan(np.radians(63.0)), 1.0),
              "shear_71": (1.0, np.tan(np.radians(71.0)), 1.0), "spread_2": (1.0, 0.0, 2.0),
              "spread_5": (1.0, 0.0, 5.0), "pressed_0.5": (1.0, 0.0, 0.5),
              "shear_27_spread_3": (1.0, 0.5, 3.0)}


@pytest.mark.parametrize("state", list(PLY_STATES))
def test_step_of_a_deformed_ply_element_holds_its_modes(state):
    """A square UD element (E1 2.5 GPa, bimodular, as the forming decks) in a deformed state:
    its stable-step estimate (the directional one of slots.CWIN) against 2 / omega_max of the
    element computed from its finite-difference stiffness and lumped masses. With the 0.9 the
    solver applies it must never exceed it (stable), and it should not throw much away.
    Measured est / crit: square 0.80 (the bimodular factor), shear 40 / 63 / 71 deg 0.89 /
    0.94 / 0.96, spread 2x / 5x 0.92 / 0.96, pressed 0.73, shear and spread 0.94. The altitude
    estimate lc / c of before gave 0.74 and 0.54 at 40 and 71 deg (it falls as cos(gamma),
    the element's true step only to 0.49 of the square's at 71 deg), and 1.14 and 1.80 for
    the tow spread to 2x and 5x its width: unstable at 0.9."""
    card = afp_card(fibre={"E1": 2.5, "compression_modulus": 0.25})
    model, x0, s = _square(card)
    f11, f12, f22 = PLY_STATES[state]
    x = x0.copy()
    x[:, 0] = f11 * x0[:, 0] + f12 * x0[:, 1]
    x[:, 1] = f22 * x0[:, 1]
    crit = _critical_step(model, s, x)
    est = float(s.dte[0])
    assert est <= crit, (est, crit)
    assert est >= 0.7 * crit, (est, crit)
    if state == "square":      # the build's estimate is the kernel's in the reference state
        assert model.dt_elem0[0] == pytest.approx(est, rel=1e-3)


@pytest.mark.parametrize("spread", [5.0, 18.0])
def test_step_of_a_spread_tow_with_the_inertia_that_follows_its_area(spread):
    """A 2 mm UD element (the decks' card and size) whose tows are spread to 5x and 18x their
    width (transverse log strain 1.6 and 2.9, the hemisphere's pole), with the rotational
    inertia the run gives it (mass_scaling.follow_area: m (A / 8 + t0^2 / 12)): its step
    estimate must hold against 2 / omega_max of its finite-difference stiffness. With the
    out-of-plane stiffness of t0 over the whole area the w mode of the transverse shear grew
    as A / A0 against fixed masses: est / crit 1.23 and 2.07 (the 2 mm quarter hemisphere
    with the non-local shear blew up at the pole at 117 ms at dt_scale 0.8). With the tows'
    coverage A0 / A the spread element's critical step is 1.25x the square's."""
    card = afp_card(fibre={"E1": 2.5, "compression_modulus": 0.25},
                    transverse={"compression_modulus": 0.1})
    m = plate_mesh((2.0, 2.0), elements=(1, 1))
    model = shell_model(m.x, m.conn, card, 0.23)
    s = init_state(model)
    crit0 = _critical_step(model, s, m.x.copy())
    a0 = model.eref[0, 8]
    s.ai[0] = spread * a0
    model.inertia[:] = model.mass * (spread * a0 / 8.0 + 0.23 ** 2 / 12.0)
    x = m.x.copy()
    x[:, 1] *= spread
    crit = _critical_step(model, s, x)
    est = float(s.dte[0])
    assert est <= crit, (est, crit)
    assert crit >= crit0, (crit, crit0)           # a spread tow does not shorten the step
