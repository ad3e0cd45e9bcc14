"""The full characterization decks of the brief and the full picture frames
(decks/characterization; make regress), against the same independent values as their short
variants in tests/verification/test_characterization.py and their stored reference
histories."""

import numpy as np
import pytest

from afpform.post.characterization import measure
from tests.reference_results import check_reference
from tests.verification.test_characterization import (
    CHAR,
    _frame_shear_spread,
    _run,
    elastica_chord_angle,
)


def _out_of_plane_by_frame(out, L=200.0, speed=0.08):
    """Frame shear angle theta [deg] (the frame kinematics at each frame's time) and the
    specimen's out-of-plane range [mm] in every frame of a picture-frame run."""
    import xml.etree.ElementTree as ET

    import meshio
    pvd = next(out.glob("*.pvd"))
    theta, zr = [], []
    for ds in ET.parse(pvd).getroot().iter("DataSet"):
        m = meshio.read(out / ds.get("file"))
        pid = m.cell_data["part_id"][0]
        z = m.points[np.unique(m.cells[0].data[pid == pid.min()]), 2]
        d = speed * float(ds.get("timestep"))
        theta.append(90.0 - 2.0 * np.degrees(np.arccos((np.sqrt(2) * L + d) / (2 * L))))
        zr.append(z.max() - z.min())
    return np.array(theta), np.array(zr)


@pytest.mark.regress
def test_full_picture_frame_with_gripping_clamps_wrinkles_at_the_measured_force(tmp_path):
    """picture_frame_wrinkles.yaml (make regress), with its calibrated shear card: the
    specimen wrinkles from a few degrees of frame shear, as the test does from 2-4 deg
    (its out-of-plane range at most 1.2x the 0.25 mm imperfection's to 2 deg, at least 4x
    from 7 deg, more than 10 mm past 25 deg; measured 2x at 6.7 deg), while the machine
    force follows the measured F_m(d) within 10 % from 5 to 70 mm (calibrated: 7.4 %,
    docs/characterization.md)."""
    out = _run(CHAR / "picture_frame_wrinkles.yaml", tmp_path / "pfw")
    c = measure(out)
    sel = (c.x >= 5.0) & (c.x <= 70.0)
    assert np.abs(c.y[sel] / c.experiment[sel] - 1).max() < 0.10
    theta, zr = _out_of_plane_by_frame(out)
    assert zr[theta <= 2.0].max() < 1.2 * zr[0]
    assert zr[theta >= 7.0].min() > 4.0 * zr[0]
    assert zr[theta > 25.0].min() > 10.0
    check_reference(out, "picture_frame_wrinkles_full", ["reaction/*/force", "energy/external",
                                                         "energy/internal"])


@pytest.mark.regress
def test_full_calibrated_picture_frame(tmp_path):
    """The full picture frame with the calibrated card (make regress): the machine force
    follows the measured F_m(d) within 10 % from 5 to 70 mm (calibrated: 4.7 %), and the
    specimen shears uniformly to the end (40.2 deg: element s.d. 0.09 deg)."""
    out = _run(CHAR / "picture_frame_calibrated.yaml", tmp_path / "pfc")
    c = measure(out)
    sel = (c.x >= 5.0) & (c.x <= 70.0)
    assert np.abs(c.y[sel] / c.experiment[sel] - 1).max() < 0.10
    mean, sd = _frame_shear_spread(out)
    assert mean == pytest.approx(c.scalars["max_shear_angle_deg"], abs=0.3) and sd < 0.5
    check_reference(out, "picture_frame_full", ["reaction/*/force", "energy/external",
                                                "energy/internal"])


@pytest.mark.regress
@pytest.mark.parametrize("deck", ["friction", "tensile", "bending_0", "bending_90"])
def test_full_characterization_decks(tmp_path, deck):
    """The full decks of the brief (make regress), each against an independent value and
    its stored reference histories (tests/reference/<deck>_full.h5): friction returns the
    input mu; the tensile strip peaks near the input curve's peak strain and localises;
    each cantilever's chord angle is the elastica of its w l^3 / B (scipy BVP)."""
    out = _run(CHAR / f"{deck}.yaml", tmp_path / deck)
    c = measure(out)
    if deck == "friction":
        assert c.scalars["mu_mean"] == pytest.approx(0.88, rel=0.01)
        series = ["contact/*/force", "tool/*/displacement", "energy/external"]
    elif deck == "tensile":
        assert 0.05 < c.scalars["strain_at_peak"] < 0.09
        series = ["reaction/*/force", "test/eps2_max", "energy/external"]
    else:
        length, eb = {"bending_0": (172.96, 1.718), "bending_90": (13.23, 7.69e-4)}[deck]
        k = 12 * 9.81e-3 * 1.193e-6 * length ** 3 / (eb * 0.23 ** 2)
        assert c.scalars["chord_angle"] == pytest.approx(elastica_chord_angle(k), abs=0.1)
        series = ["nodes/*/position", "energy/external"]
    check_reference(out, f"{deck}_full", series)
