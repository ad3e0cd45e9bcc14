"""Characterization decks (short variants here, full ones under `make regress`), afpform post
and afpform calibrate, against the brief's measured data and known parameters."""

import subprocess
import sys

import numpy as np
import pytest

from afpform.post.calibrate import calibrate, load_calibration
from afpform.post.characterization import experiment_at, measure
from tests.helpers import ROOT
from tests.reference_results import check_reference

BENDING_TOL = 0.5      # deg: short variant (coarse mesh, faster ramp) against the elastica
CHAR = ROOT / "decks" / "characterization"
# short variants: the brief's set-ups on coarser meshes and shorter schedules
FRICTION_SHORT = ["curves.press.x=[0, 5]", "curves.pull.x=[0, 6, 7, 25]", "control.end_time=25"]
TENSILE_SHORT = ["parts.strip.mesh.plate={size: [30, 20], elements: [6, 2]}", "test.width=20"]
BENDING_SHORT = ["parts.tow.mesh.plate.elements=[10, 2]",
                 "curves.gravity_ramp={x: [0, 800, 1200], y: [0, 1, 1]}", "control.end_time=1200"]
# the calibration's deck: half the elements (half the steps) and half the schedule, 5x faster
BENDING_CAL = ["parts.tow.mesh.plate.elements=[5, 1]",
               "curves.gravity_ramp={x: [0, 400, 600], y: [0, 1, 1]}", "control.end_time=600"]


def _run(deck, out, sets=()):
    args = [sys.executable, "-m", "afpform.cli", "run", str(deck), "--out", str(out),
            "--no-progress", "--threads", "1"]
    for s in sets:
        args += ["--set", s]
    res = subprocess.run(args, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr[-2000:]
    return out


def _post(out):
    res = subprocess.run([sys.executable, "-m", "afpform.cli", "post", str(out)],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    return res.stdout


@pytest.fixture(scope="module")
def tensile_short(tmp_path_factory):
    """The tensile deck's short variant, run once for the tests that read it (the deck
    test and the calibrations' truth), with afpform post's files (post/tensile.csv)."""
    out = _run(CHAR / "tensile.yaml", tmp_path_factory.mktemp("tensile") / "t", TENSILE_SHORT)
    _post(out)
    return out


def test_experiment_pieces_and_tables():
    """Polynomial pieces (the brief's F_m(d) form), tables and values."""
    spec = {"polynomial": [{"upto": 5, "coefficients": [1, 2]}, {"coefficients": [0, 0, 1]}],
            "scale": 2.0}
    x = np.array([0.0, 5.0, 6.0])
    assert experiment_at(spec, x) == pytest.approx([2.0, 22.0, 72.0])
    t = {"table": {"x": [0, 1], "y": [0, 10]}}
    got = experiment_at(t, np.array([0.5, 2.0]))
    assert got[0] == pytest.approx(5.0) and np.isnan(got[1])
    assert experiment_at({"value": 41.5}, np.zeros(2)) == pytest.approx([41.5, 41.5])


@pytest.mark.parametrize("mu", [0.22, 1.68])
def test_friction_deck_returns_the_input_mu(tmp_path, mu):
    """The brief's sled (short schedule): afpform post's mu equals the input within 1 %."""
    out = _run(CHAR / "friction.yaml", tmp_path / "f",
               [*FRICTION_SHORT, f"contacts.0.friction={mu}", f"test.experiment.value={mu}"])
    text = _post(out)
    c = measure(out)
    assert c.scalars["mu_mean"] == pytest.approx(mu, rel=0.01)
    assert c.scalars["slide_distance"] > 2.0
    assert "mu_mean" in text and (out / "post" / "friction.csv").is_file()
    assert (out / "post" / "friction.png").stat().st_size > 1000
    if mu == 1.68:
        check_reference(out, "friction_short", ["contact/*/force", "tool/*/displacement",
                                                "energy/external"])


def test_tensile_deck_follows_the_transverse_curve_then_localises(tensile_short):
    """Before the peak sigma_T = F / (b t) follows the brief's calibrated curve (the input) within
    5 %; after it the strain localises in one element row and the global stress drops."""
    out = tensile_short
    c = measure(out)
    pre = (c.x > 0.035) & (c.x < 0.06)
    rel = np.abs(c.y[pre] - c.experiment[pre]) / c.experiment[pre]
    assert rel.max() < 0.05
    assert 0.05 < c.scalars["strain_at_peak"] < 0.09
    assert c.scalars["peak_stress"] == pytest.approx(3.8e-5, rel=0.05)
    assert c.y[-1] < 0.6 * c.scalars["peak_stress"]                 # localised: softened
    check_reference(out, "tensile_short", ["reaction/*/force", "test/eps2_max",
                                           "energy/external"])


def test_calibrate_recovers_a_known_scalar(tmp_path, tensile_short):
    """Start 30 % off (transverse.scale = 1.3) and calibrate the peak stress against the value
    simulated with the true scale 1: the secant returns 1 within 1 %."""
    truth = measure(tensile_short)
    target = truth.scalars["peak_stress"]
    f = tmp_path / "calib.yaml"
    sets = "\n".join(f"  {s.split('=', 1)[0]}: {s.split('=', 1)[1]}" for s in TENSILE_SHORT)
    f.write_text(f"deck: {CHAR / 'tensile.yaml'}\nout: {tmp_path / 'cal'}\n"
                 "parameter: {path: materials.t800_3900_2.transverse.scale, start: 1.3}\n"
                 f"target: {{scalar: peak_stress, value: {target!r}}}\n"
                 f"tolerance: 1.0e-3\nmax_iterations: 6\nworkers: 2\nset:\n{sets}\n")
    cal = load_calibration(f)
    res = calibrate(cal, echo=lambda s: None)
    assert res["converged"]
    assert res["value"] == pytest.approx(1.0, rel=0.01)
    card = (tmp_path / "cal" / "calibrated.yaml").read_text()
    assert "transverse" in card and (tmp_path / "cal" / "iterations.png").is_file()


def _calib_file(tmp_path, name, body, sets):
    f = tmp_path / f"{name}.yaml"
    lines = "\n".join(f"  {k}: {v}" for k, v in sets.items())
    f.write_text(body + f"out: {tmp_path / name}\nworkers: 2\nset:\n{lines}\n")
    return load_calibration(f)


def test_calibrate_recovers_a_bending_modulus_30_percent_off(tmp_path):
    """Bending modulus across the fibres started at 1.3 x the truth, calibrated against the
    chord angle simulated with the truth: the secant returns it within 1 %. Truth and
    iterations on the coarse, fast variant BENDING_CAL (the chord angle 41.7 deg against
    the elastica's 41.49: the deck's accuracy is the elastica test's business, this one
    needs the same deck on both sides)."""
    true_e2 = 7.69e-4
    truth = measure(_run(CHAR / "bending_90.yaml", tmp_path / "truth", BENDING_CAL))
    sets = dict(s.split("=", 1) for s in BENDING_CAL)
    cal = _calib_file(tmp_path, "cal_b", f"deck: {CHAR / 'bending_90.yaml'}\n"
                      "parameter: {path: materials.t800_3900_2.bending.E2, "
                      f"start: {1.3 * true_e2}}}\n"
                      f"target: {{scalar: chord_angle, value: {truth.scalars['chord_angle']!r}}}\n"
                      "tolerance: 1.0e-4\nmax_iterations: 6\n", sets)
    res = calibrate(cal, echo=lambda s: None)
    assert res["converged"]
    assert res["value"] == pytest.approx(true_e2, rel=0.01)


def test_calibrate_recovers_a_transverse_curve_scaled_by_0_6(tmp_path, tensile_short):
    """The transverse curve started at 0.6 x the truth, calibrated point-wise against the
    tensile test simulated with the truth (as a CSV experiment): returns the true curve
    within 1 % at every point."""
    truth_out = tensile_short
    from afpform.deck import load_deck
    d = load_deck(CHAR / "tensile.yaml")
    c = d.data["curves"]["t800_3900_2_transverse"]
    x, y = np.asarray(c["x"]), np.asarray(c["y"])
    sets = dict(s.split("=", 1) for s in TENSILE_SHORT)
    sets["curves.t800_3900_2_transverse"] = f"{{x: {x.tolist()}, y: {(0.6 * y).tolist()}}}"
    sets["test.experiment"] = (f"{{csv: {{path: {truth_out / 'post' / 'tensile.csv'}, "
                               "x: eps_ln, y: sigma_T}}")
    cal = _calib_file(tmp_path, "cal_c", f"deck: {CHAR / 'tensile.yaml'}\n"
                      "parameter: {curve: t800_3900_2_transverse}\n"
                      "tolerance: 2.0e-3\nmax_iterations: 12\ndamping: 0.8\n", sets)
    res = calibrate(cal, echo=lambda s: None)
    assert res["converged"]
    got = np.interp(x, res["x"], res["y"])               # on the original points
    assert got[1:] == pytest.approx(y[1:], rel=0.01)
    assert len(res["x"]) > len(x)                         # points added past the peak


def test_compared_range_keeps_its_end_points():
    """The table points at the ends of `range` count although their interpolated abscissa
    misses the bound by rounding (measured: 4.99995 and 70.00003 mm for [5, 70])."""
    from afpform.post.calibrate import in_range
    x = np.array([4.9, 4.99995, 5.0, 40.0, 70.00003, 70.2, np.nan])
    assert in_range(x, (5.0, 70.0)).tolist() == [False, True, True, True, True, False, False]


def test_additive_correction_is_one_newton_step_for_a_uniform_shear():
    """For a uniformly sheared frame F(d) = gain(d) G(gamma(d)) exactly (virtual work,
    tau = G tan gamma): the additive correction with damping 1 lands on the target table in
    one step at the compared points; the points past them take the last increment, the
    first point and the uncompared ones before the range are kept."""
    from afpform.post.calibrate import _corrected
    from afpform.post.characterization import TestCurve
    L, t = 200.0, 0.956
    d = np.linspace(0.1, 80.0, 400)
    cos_a = (np.sqrt(2) * L + d) / (2 * L)
    theta = np.pi / 2 - 2 * np.arccos(cos_a)
    gain = L * L * t * np.tan(theta) / (L * np.sqrt(1 - cos_a ** 2))
    gam = np.array([0.0, 1.0, 3.0, 6.0, 10.0, 15.0, 20.0, 30.0, 40.0])     # table (deg)
    G_true = 1e-4 * (1.0 + 0.05 * gam)
    G_start = 0.6 * G_true
    sim = gain * np.interp(np.degrees(theta), gam, G_start)
    exp = gain * np.interp(np.degrees(theta), gam, G_true)
    c = TestCurve("picture_frame", "d", "F", d, sim, exp, {}, np.degrees(theta), gain)
    gx = np.interp(gam, c.x_local, c.x, left=np.nan, right=np.nan)
    ok = (gx >= 5.0) & (gx <= 70.0)
    ok[0] = False
    new = _corrected(G_start, ok, np.interp(gx, d, sim), np.interp(gx, d, exp), gx, c, 1.0)
    assert new[ok] == pytest.approx(G_true[ok], rel=1e-4)      # (gain sampled at 400 d)
    last = np.flatnonzero(ok)[-1]
    assert new[last + 1:] == pytest.approx(G_start[last + 1:] + (G_true - G_start)[last])
    assert new[0] == G_start[0] and new[1] == G_start[1]


def test_calibrate_rejects_bad_files(tmp_path):
    from afpform.post.calibrate import CalibrationError
    f = tmp_path / "c.yaml"
    f.write_text(f"deck: {CHAR / 'tensile.yaml'}\nparameter: {{path: a.b}}\nfoo: 1\n")
    with pytest.raises(CalibrationError, match=r"c.yaml:3:1: unknown key 'foo'"):
        load_calibration(f)
    f.write_text(f"deck: {CHAR / 'tensile.yaml'}\nparameter: {{table: a.b}}\nrange: [5, 2]\n")
    with pytest.raises(CalibrationError, match=r"c.yaml:3:1: range must be \[xmin, xmax\]"):
        load_calibration(f)
    f.write_text(f"deck: {CHAR / 'tensile.yaml'}\nparameter: {{table: a, curve: b}}\n")
    with pytest.raises(CalibrationError, match="exactly one of 'path'"):
        load_calibration(f)
    f.write_text("deck: nowhere.yaml\nparameter: {path: a}\n")
    with pytest.raises(CalibrationError, match="deck not found"):
        load_calibration(f)
    res = subprocess.run([sys.executable, "-m", "afpform.cli", "calibrate", str(f)],
                         capture_output=True, text=True)
    assert res.returncode == 2 and "Traceback" not in res.stderr




def elastica_chord_angle(k):
    """Chord angle [deg] of a cantilever under its own weight, k = w l^3 / B, from the
    elastica B theta'' = -w (l - s) cos(theta), theta(0) = 0, theta'(l) = 0 (scipy BVP)."""
    from scipy.integrate import solve_bvp
    s = np.linspace(0.0, 1.0, 201)
    sol = solve_bvp(lambda s, y: np.vstack([y[1], -k * (1 - s) * np.cos(y[0])]),
                    lambda a, b: np.array([a[0], b[1]]), s, np.vstack([0.3 * s, 0 * s]),
                    tol=1e-10, max_nodes=100000)
    th = sol.sol(s)[0]
    return np.degrees(np.arctan2(np.trapezoid(np.sin(th), s), np.trapezoid(np.cos(th), s)))


def test_bending_deck_chord_angle_is_the_elastica(tmp_path):
    """Peirce cantilever across the fibres (short variant): with the measured modulus and the
    measured overhang, w l^3 / B = 12 g rho l^3 / (E_b t^2) = 8.0, whose elastica chord angle
    is 41.49 deg (the test's 41.5 deg); the simulated chord angle matches it."""
    out = _run(CHAR / "bending_90.yaml", tmp_path / "b", BENDING_SHORT)
    c = measure(out)
    g, rho, l, eb, t = 9.81e-3, 1.193e-6, 13.23, 7.69e-4, 0.23
    k = 12 * g * rho * l ** 3 / (eb * t * t)
    assert k == pytest.approx(8.0, rel=0.002)
    ref = elastica_chord_angle(k)
    assert ref == pytest.approx(41.5, abs=0.05)
    assert c.scalars["chord_angle"] == pytest.approx(ref, abs=BENDING_TOL)
    assert c.scalars["B_at_41.5deg"] == pytest.approx(4.95e-6, rel=0.01)   # 4.95e-3 N mm^2
    check_reference(out, "bending_90_short", ["nodes/*/position", "energy/external"])


PF_SHORT = ["parts.specimen.mesh.plate.elements=[10, 10]", "control.end_time=300"]


def frame_force_by_virtual_work(d, card, L=200.0, t0=0.956, speed=0.08):
    """Machine force [kN] of a clamped square frame sheared uniformly by theta(d), from the
    card alone (not the solver): F = V (tau + tau_v + s_c) dgamma/dd, with tau = G(gamma)
    tan(gamma) (G piecewise linear in gamma through the card's (cos phi, G cos phi) table),
    the viscous tau_v = eta dgamma/dt, and the fibre spacing's compression (lambda2 =
    cos gamma, sigma2 = Ec2 ln cos gamma, or sc tanh(Ec2 ln cos gamma / sc) with a
    compression limit sc) working through s_c = -sigma2 tan(gamma)."""
    rt = card["shear"]["reference_table"]
    c, gc = np.asarray(rt["cos_phi"]), np.asarray(rt["G_cos_phi"])
    G = np.where(c > 0, gc / np.where(c > 0, c, 1.0), gc[1] / c[1])
    cos_a = (np.sqrt(2) * L + d) / (2 * L)
    gam = np.pi / 2 - 2 * np.arccos(cos_a)
    dgdd = 1.0 / (L * np.sqrt(1 - cos_a ** 2))
    tau = np.interp(gam, np.arcsin(c), G) * np.tan(gam)
    tau_v = card["shear"]["viscosity"]["eta"] * dgdd * speed
    tr = card["transverse"]
    e2 = np.log(np.cos(gam))
    s2 = tr["compression_modulus"] * e2
    if tr.get("compression_limit"):
        s2 = tr["compression_limit"] * np.tanh(s2 / tr["compression_limit"])
    s_c = -s2 * np.tan(gam)
    return L * L * t0 * (tau + tau_v + s_c) * dgdd, np.degrees(gam)


def test_picture_frame_shears_uniformly_and_its_force_is_the_virtual_work(tmp_path):
    """The brief's picture frame, clamped, on a coarse mesh to 24 mm (10 deg): every element
    shears by the frame angle theta(d) (closed form), and the machine force (the virtual
    work of the ties, afpform post) is the virtual work of that uniform shear computed from
    the card's G table, viscosity and compression modulus (within 3 % from 3 mm on,
    measured 0.6 %); the energy balances and the mass-scaled run stays quasi-static (KE < 1 %
    of IE)."""
    import h5py

    from afpform.deck import load_deck
    out = _run(CHAR / "picture_frame.yaml", tmp_path / "pf", PF_SHORT)
    with h5py.File(out / "results.h5", "r") as f:
        s = f["summary"].attrs
        assert s["energy_error"] < 1e-3
        h = f["histories"]
        n = int(h.attrs["nrows"])
        ke, ie = h["energy/kinetic"][:n], h["energy/internal"][:n]
        assert (ke[n // 4:] < 0.01 * ie[n // 4:]).all()
    c = measure(out)
    card = load_deck(CHAR / "picture_frame.yaml").data["materials"]["t800_3900_2"]
    ref, theta = frame_force_by_virtual_work(c.x, card)
    sel = c.x > 3.0
    assert np.abs(c.y[sel] / ref[sel] - 1).max() < 0.03
    mean, sd = _frame_shear_spread(out)
    assert mean == pytest.approx(theta[-1], abs=0.02)           # measured: 1e-5 deg
    assert sd < 0.1                                             # measured: 0.005 deg


def _frame_shear_spread(out):
    """Mean and standard deviation [deg] of the specimen's element shear angles in the last
    frame (the specimen is the first part)."""
    import meshio
    m = meshio.read(sorted((out / "frames").glob("*.vtu"))[-1])
    pid = m.cell_data["part_id"][0]
    sh = m.cell_data["shear_angle"][0][pid == pid.min()]
    return sh.mean(), sh.std()


def test_calibrated_picture_frame_follows_the_measured_force(tmp_path):
    """The picture frame with the shipped calibrated shear card (short variant: coarse mesh to
    24 mm): the machine force lies within 5 % of the brief's measured F_m(d) from 5 mm on
    (a uniform shear's force does not depend on the mesh), against the stored reference."""
    out = _run(CHAR / "picture_frame_calibrated.yaml", tmp_path / "pfc", PF_SHORT)
    c = measure(out)
    sel = c.x >= 5.0
    assert np.abs(c.y[sel] / c.experiment[sel] - 1).max() < 0.05
    check_reference(out, "picture_frame_short", ["reaction/*/force", "energy/external",
                                                 "energy/internal"])


def test_gripping_clamps_hold_a_uniformly_sheared_frame_short(tmp_path):
    """picture_frame_wrinkles.yaml (clamps with a grip of 0.02 N/mm; fibre-spacing
    compression 3e-2 GPa saturating at its limit of 6e-6 GPa) on the coarse short mesh to
    24 mm, whose 20 mm shells do not wrinkle (the out-of-plane range of the 0.25 mm
    imperfection grows from 0.47 to 0.71 mm): the clamps hold the uniform shear, so the
    machine force is the virtual work of that shear from the deck's card, the limited
    compression sc tanh(Ec2 ln cos theta / sc) included (within 3 %; measured 1.3 %; at
    20 mm 4.6 N, 18.4 N without the limit), against the stored reference."""
    from afpform.deck import load_deck
    deck = CHAR / "picture_frame_wrinkles.yaml"
    out = _run(deck, tmp_path / "pfw", PF_SHORT)
    c = measure(out)
    card = load_deck(deck).data["materials"]["t800_3900_2"]
    ref, _ = frame_force_by_virtual_work(c.x, card)
    sel = c.x > 3.0
    assert np.abs(c.y[sel] / ref[sel] - 1).max() < 0.03
    check_reference(out, "picture_frame_wrinkles_short", ["reaction/*/force", "energy/external",
                                                          "energy/internal"])
