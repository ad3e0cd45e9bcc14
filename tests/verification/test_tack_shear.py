"""Tack in shear (contacts.tack_shear): a bonded ply holds against slip up to the bond's shear
strength times its area, whatever the normal force, and slides beyond it."""

import numpy as np
import pytest

from afpform.deck import load_deck
from afpform.solver.integrator import Integrator
from afpform.solver.setup import build_model
from tests.helpers import STEEL_CARD, materials_yaml

T_RAMP = 20.0          # ms: the pull's ramp to twice the bond's shear capacity
TAU = 1.0e-5           # GPa (0.01 MPa): the bond's shear strength
SIDE = 10.0            # mm: the bonded ply's side (area 100 mm^2)


def _deck(tmp_path, tack_shear):
    """A steel square (4 x 4 shells) bonded by tack to a clamped steel sheet under it, its
    mid-surface 1e-9 mm inside the contact thickness (touching: the bond forms in the first
    step, at a normal force far below the pull), held in z and in its rotations, pulled
    along x by equal forces at its 25 nodes rising to 2 tau A over T_RAMP."""
    cap = TAU * SIDE * SIDE                       # kN
    shear = "" if tack_shear is None else f", tack_shear: {tack_shear}"
    text = f"""
afpform: 1
title: a bonded square pulled along its substrate
curves:
  ramp: {{x: [0, {T_RAMP}], y: [0, 1]}}
{materials_yaml(STEEL_CARD)}parts:
  sub:
    mesh: {{plate: {{size: [30, 30], elements: [7, 7], origin: [-10, -10, 0]}}}}
    section: {{material: steel, thickness: 0.5}}
  top:
    mesh: {{plate: {{size: [{SIDE}, {SIDE}], elements: [4, 4], origin: [0, 0, {0.5 - 1e-9}]}}}}
    section: {{material: steel, thickness: 0.5}}
sets:
  top_all: {{part: top, select: {{all: true}}}}
  sub_all: {{part: sub, select: {{all: true}}}}
boundary:
  - {{set: sub_all, fix: all}}
  - {{set: top_all, fix: [uy, uz, rx, ry, rz]}}
loads:
  point: [{{set: top_all, force: [{2.0 * cap / 25}, 0, 0], curve: ramp}}]
contacts:
  - {{slave: top, master: sub, friction: 0.3, tack: 1.0e-5, two_way: false{shear}}}
control: {{end_time: {T_RAMP}}}
"""
    p = tmp_path / "deck.yaml"
    p.write_text(text)
    return load_deck(p)


def _slip_history(deck):
    """(t, mean ux of the pulled square) at 100 instants of the ramp."""
    model = build_model(deck)
    it = Integrator(model)
    top = np.flatnonzero(np.array(model.part_names)[model.node_part] == "top")
    ts = np.linspace(0.0, T_RAMP, 101)[1:]
    ux = []
    for t in ts:
        it.advance(t)
        ux.append(float(np.mean(it.state.x[top, 0] - model.x0[top, 0])))
    return ts, np.array(ux)


def test_a_bonded_ply_holds_until_the_bond_shear_capacity_then_slides(tmp_path):
    """Pull F(t) = 2 tau A t / T: the square sticks (elastic stick displacement only, below
    1e-4 mm) while F < tau A and slides once F passes it, so it leaves its place at t = T / 2
    (the stick spring's elastic share is 2e-6 mm: the onset is within 2 % of T)."""
    ts, ux = _slip_history(_deck(tmp_path, TAU))
    onset = ts[np.argmax(ux > 1e-4)]
    assert np.all(ux[ts < 0.48 * T_RAMP] < 1e-4)
    assert onset == pytest.approx(0.5 * T_RAMP, abs=0.02 * T_RAMP)
    # past the onset the net force (F - tau A) accelerates the square: ux grows
    assert ux[-1] > 1.0


def test_without_tack_shear_a_bond_under_no_pressure_does_not_hold_in_shear(tmp_path):
    """The same square with tack alone (normal strength only): at no pressure it slides
    from the start of the pull (the friction cap mu max(f_n, 0) is nil)."""
    ts, ux = _slip_history(_deck(tmp_path, None))
    assert ux[ts <= 0.25 * T_RAMP][-1] > 1e-2

