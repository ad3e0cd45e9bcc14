"""The non-local shear angle of the afp_ud law (physics.nonlocal_shear, shear.nonlocal_length):
its weights against their definition evaluated by brute force, a homogeneous shear against the
closed form of the local law, and the tangent of a perturbed shear (the mechanism of the
regularisation) against its linearisation."""

import numpy as np
import pytest

from afpform.deck import load_deck
from afpform.errors import DeckError
from afpform.model.build import shell_model
from afpform.model.mesh import plate_mesh
from afpform.physics.materials import afp_ud
from afpform.physics.nonlocal_shear import average_shear, neighbourhoods
from afpform.physics.shell_bt import shell_forces
from afpform.solver.bundles import shell_force_args
from afpform.solver.setup import build_model
from afpform.solver.state import init_state
from tests.helpers import afp_ply, materials_yaml
from tests.verification.test_afp_ud import COS_PHI, G_COS_PHI, afp_card

L = 6.35     # the tow width [mm]


def _brute_weights(xc, area, group, length, e):
    r2 = ((xc - xc[e]) ** 2).sum(axis=1)
    q = np.clip(1.0 - r2 / length ** 2, 0.0, None)
    w = np.where(group == group[e], area * q * q, 0.0)
    return w / w.sum()


def test_weights_are_the_normalised_bell_within_the_part():
    """Two plates side by side (two groups, 1.7 and 2.3 mm cells, one lifted out of plane, one
    element without regularisation): each row is the normalised A_j (1 - r^2/l^2)^2 over the
    elements of its group within l, computed here by brute force; a linear field is averaged
    to its value at interior elements (the bell is symmetric)."""
    rng = np.random.default_rng(3)
    a = plate_mesh((40.0, 30.0), elements=(23, 17))
    b = plate_mesh((30.0, 30.0), elements=(13, 13))
    xa = a.x[a.conn].mean(axis=1)
    xb = b.x[b.conn].mean(axis=1) + np.array([40.5, 0.0, 0.3])
    xc = np.vstack([xa, xb])
    area = np.concatenate([np.full(len(xa), (40 / 23) * (30 / 17)), np.full(len(xb), (30 / 13) ** 2)])
    area *= 1.0 + 0.1 * rng.random(len(area))
    group = np.r_[np.zeros(len(xa), int), np.ones(len(xb), int)]
    length = np.r_[np.full(len(xa), L), np.full(len(xb), 4.0)]
    length[7] = 0.0
    elems, ptr, idx, w = neighbourhoods(xc, area, group, length)
    assert 7 not in elems and len(elems) == len(xc) - 1
    for i, e in enumerate(elems):
        ref = _brute_weights(xc, area, group, length[e], e)
        row = np.zeros(len(xc))
        row[idx[ptr[i]:ptr[i + 1]]] = w[ptr[i]:ptr[i + 1]]
        assert np.abs(row - ref).max() < 1e-14
    # uniform areas: interior elements of plate a (the disc of radius l inside it) average a
    # linear field to its value
    elems, ptr, idx, w = neighbourhoods(xa, np.ones(len(xa)), np.zeros(len(xa), int),
                                        np.full(len(xa), L))
    f = 0.3 * xa[:, 0] - 0.2 * xa[:, 1]
    fb = np.add.reduceat(w * f[idx], ptr[:-1])
    inner = (xa[:, 0] > L) & (xa[:, 0] < 40 - L) & (xa[:, 1] > L) & (xa[:, 1] < 30 - L)
    assert inner.sum() > 50
    assert np.abs(fb - f)[inner].max() < 1e-12
    assert np.abs(fb - f)[~inner].max() > 0.1     # one-sided at the edges


def _strip(n, h, card):
    """A strip of n x 1 elements across the fibres (fibres along x, h mm cells, the rows along
    y): row j slid by x = tan(gamma_j) y relative to row j - 1 is the UD simple shear gamma_j."""
    m = plate_mesh((h, n * h), elements=(1, n))
    model = shell_model(m.x, m.conn, card, 0.23)
    return model, m.x.copy(), init_state(model)


def _shear_rows(model, x0, s, gam, h):
    """Nodes at the slides of the rows' angles gam (n,); two element passes with the non-local
    angle between them; returns the work-conjugate tau of each element."""
    yrow = np.round(x0[:, 1] / h).astype(int)
    u = np.concatenate([[0.0], np.cumsum(h * np.tan(gam))])
    s.x[:] = x0
    s.x[:, 0] += u[yrow]
    for _ in range(2):
        shell_forces(*shell_force_args(model, s, 1e-3))
        if len(model.nl_elem):
            average_shear(model.nl_ptr, model.nl_idx, model.nl_w, model.nl_elem, s.hist)
    # Cauchy shear of the UD slide: sigma_ab = tau cos^2 gamma; N = t sigma, t = t0 (J = 1)
    return s.Nm[:, 2] / (s.thick * np.cos(gam) ** 2)


def _G(gam):
    gdeg, G = afp_ud.reference_table_to_G(COS_PHI, G_COS_PHI)
    return 2.0 * np.interp(gam, np.radians(gdeg), G)


@pytest.mark.parametrize("deg", [5.0, 15.0, 40.0])
def test_homogeneous_shear_is_the_local_law(deg):
    """A uniform slide: the neighbourhood's mean angle is the element's own, so the stress is
    the local law's closed form G(gamma) tan(gamma) (G from the card's table, scale 2), and
    the same with and without the length."""
    gam = np.full(12, np.radians(deg))
    tau_l = _shear_rows(*_strip(12, 2.0, afp_card())[:3], gam, 2.0)
    model, x0, s = _strip(12, 2.0, afp_card(shear={"nonlocal_length": L}))
    assert len(model.nl_elem) == 12
    tau_n = _shear_rows(model, x0, s, gam, 2.0)
    ref = _G(gam) * np.tan(gam)
    assert np.abs(tau_n / ref - 1).max() < 1e-9
    assert np.abs(tau_n - tau_l).max() < 1e-12 * ref.max()


def test_short_waves_stiffen_where_the_local_law_softens():
    """At 15 deg the card's tau(gamma) falls (tau' < 0: a local ply shears in a band one
    element wide). Perturbed by d sin(k y) about it, the non-local stress changes by
    G(g0)/cos^2(g0) dg_j + G'(g0) tan(g0) sum_i w_ji dg_i (the linearisation, G' the table's
    slope): for the shortest wave (2 h) the tangent is positive, for a wave much longer than
    l it is about the local, negative one."""
    h, n, g0, d = 1.0, 60, np.radians(15.0), 2e-5
    gdeg, G = afp_ud.reference_table_to_G(COS_PHI, G_COS_PHI)
    seg = np.searchsorted(np.radians(gdeg), g0) - 1
    dG = 2.0 * (G[seg + 1] - G[seg]) / np.radians(gdeg[seg + 1] - gdeg[seg])
    assert dG < 0
    tan_local = _G(g0) / np.cos(g0) ** 2 + dG * np.tan(g0)
    assert tan_local < 0
    model, x0, s = _strip(n, h, afp_card(shear={"nonlocal_length": L}))
    base = _shear_rows(model, x0, s, np.full(n, g0), h)
    W = np.zeros((n, n))
    for i, e in enumerate(model.nl_elem):
        W[e, model.nl_idx[model.nl_ptr[i]:model.nl_ptr[i + 1]]] = model.nl_w[model.nl_ptr[i]:model.nl_ptr[i + 1]]
    y = (np.arange(n) + 0.5) * h
    mid = slice(10, n - 10)
    for wave in (2 * h, 60 * h):
        dg = d * np.sin(2 * np.pi * y / wave + 0.3)
        dtau = _shear_rows(model, x0, s, g0 + dg, h) - base
        lin = _G(g0) / np.cos(g0) ** 2 * dg + dG * np.tan(g0) * (W @ dg)
        assert np.abs(dtau - lin)[mid].max() < 0.01 * np.abs(lin[mid]).max()
        slope = np.sum(dtau[mid] * dg[mid]) / np.sum(dg[mid] ** 2)
        if wave == 2 * h:
            assert slope > 0.5 * _G(g0)
        else:
            # 10 l long: the average smooths it by a few per cent (1 - w_hat(k))
            assert tan_local <= slope <= 0.85 * tan_local
    # the local law softens at every wavelength
    ml, x0l, sl = _strip(n, h, afp_card())
    bl = _shear_rows(ml, x0l, sl, np.full(n, g0), h)
    dg = d * np.sin(np.pi * y / h + 0.3)
    dl = _shear_rows(ml, x0l, sl, g0 + dg, h) - bl
    assert np.sum(dl[mid] * dg[mid]) / np.sum(dg[mid] ** 2) == pytest.approx(tan_local, rel=0.01)


def nonlocal_deck(length) -> str:
    """A 20 x 10 mm soft ply (10 x 5 shells) with shear.nonlocal_length = length (YAML)."""
    shear = ("{bilinear: {G: 1.0e-4, G_lock: 1.0e-3, gamma_lock: 40}, nonlocal_length: "
             f"{length}}}")
    return ("\nafpform: 1\n" + materials_yaml(afp_ply(shear=shear))
            + "parts:\n  ply:\n    section: {material: ply, thickness: 0.23}\n"
            "    mesh: {plate: {size: [20, 10], elements: [10, 5]}}\ncontrol: {end_time: 1}\n")


def test_deck_key_builds_the_weights_and_rejects_a_bad_length(tmp_path):
    p = tmp_path / "d.yaml"
    p.write_text(nonlocal_deck('"0.635 cm"'))
    model = build_model(load_deck(p))
    assert len(model.nl_elem) == 50
    rows = np.diff(model.nl_ptr)
    # 2 mm cells, radius 6.35 mm (0.635 cm): the cells (i, j) with i^2 + j^2 < 10.08 that
    # the 10 x 5 plate holds: 31 about its middle row, 13 at a corner
    assert rows.max() == 31 and rows.min() == 13
    p.write_text(nonlocal_deck("-1"))
    with pytest.raises(DeckError) as exc:
        load_deck(p)
    msg = str(exc.value)
    assert "materials.ply.shear.nonlocal_length" in msg and "d.yaml:9:" in msg and "> 0" in msg
