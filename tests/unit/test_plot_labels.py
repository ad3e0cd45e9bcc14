"""Plot labels of the characterization tests: quantity and unit in the deck's unit system."""
import numpy as np

from afpform.post.characterization import TestCurve as Curve
from afpform.post.characterization import axis_label, experiment_legend, label_curve


def _curve(test):
    x = np.linspace(0.0, 1.0, 3)
    return Curve(test, "x", "y", x, x, np.full(3, np.nan))


def test_axis_units_follow_the_deck_unit_system():
    mm_ms_kg = {"length": "mm", "time": "ms", "mass": "kg"}
    # kg mm / ms^2 = 1e3 N = kN; kN / mm^2 = 1e9 Pa = GPa
    assert axis_label("true stress", "stress", mm_ms_kg) == "true stress [GPa]"
    assert axis_label("force", "force", mm_ms_kg) == "force [kN]"
    assert axis_label("force", "force", {"length": "m", "time": "s", "mass": "kg"}) == "force [N]"
    # t mm / s^2 = 1e3 kg * 1e-3 m / s^2 = N; N / mm^2 = MPa
    assert axis_label("stress", "stress", {"length": "mm", "time": "s", "mass": "t"}) == \
        "stress [MPa]"
    assert axis_label("mu", "dimensionless", None) == "mu [-]"
    assert axis_label("angle", "angle", None) == "angle [deg]"


def test_label_curve_title_and_experiment_source():
    deck = {"title": "Tensile test, matrix direction", "units": {"length": "mm", "time": "ms",
                                                                  "mass": "kg"}}
    test = {"type": "tensile", "experiment": {"table": {"x": [0, 1], "y": [0, 1]},
                                              "source": "brief, calibrated curve"}}
    c = label_curve(_curve("tensile"), deck, test)
    assert c.x_label == "log strain eps_ln [-]" and c.y_label == "true stress sigma_T [GPa]"
    assert c.title == "Tensile test, matrix direction (tensile test)"
    assert experiment_legend(c) == "experiment (brief, calibrated curve)"
    f = label_curve(_curve("friction"), {}, {"type": "friction"})
    assert f.x_label == "slide distance [mm]" and experiment_legend(f) == "experiment"
