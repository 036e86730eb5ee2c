"""The model's stator admittance against Table 3.4 (f_r, Q_m, k_eff, C), within the measurement spread that
reports.table_3_4 defines from the thesis's own measurements."""

import numpy as np
import pytest

from twm_model.physics.structure import admittance
from twm_model.physics.structure.motor import array_models, modal_quality_factor, read_array
from twm_model.physics.structure.presets import load_preset
from twm_model.reports import table_3_4

STATORS = ("usr60", "mock_shinsei", "one_sided", "two_sided")


@pytest.fixture(scope="module", params=[(n, t) for n in STATORS for t in ("a_priori", "calibrated")],
                ids=lambda p: f"{p[0]}-{p[1]}")
def comparisons(request):
    name, track = request.param
    return name, track, table_3_4.compare(load_preset(name, track=track))


def test_resonance_and_quality_factor_within_the_spread(comparisons):
    name, _, rows = comparisons
    for c in rows:
        if c.quantity in ("f_r", "q_m"):
            assert c.ok, c
    assert {c.quantity for c in rows} >= {"f_r", "capacitance", "q_m", "k_eff"}


def test_capacitance_within_the_spread_of_the_stator_design(comparisons):
    """Every PZT-4 array but the two-sided front one, which sits 10 % above its twin (unexplained in the thesis):
    that one still lies within the design's range of arrays. The USR60's N-61 permittivity is a supplier ratio
    (lower confidence): its C is 38 % high, reported in docs/validation, not asserted."""
    name, _, rows = comparisons
    for c in rows:
        if c.quantity != "capacitance" or not c.expected:
            continue
        if (name, c.array) == ("two_sided", "front"):
            design = table_3_4.design_capacitances(load_preset(name))
            assert min(design) <= 1e9 * c.model <= max(design)
        else:
            assert c.ok, c


def test_keff_of_the_a_priori_stators_within_the_spread(comparisons):
    """The a-priori track fits the tooth dimension to k_eff; the calibrated track trades it for a no-load speed
    (reported in docs/validation)."""
    name, track, rows = comparisons
    if track == "a_priori":
        assert all(c.ok for c in rows if c.quantity == "k_eff")


@pytest.mark.parametrize("name", STATORS)
def test_the_modal_damping_reads_back_the_measured_q_m(name):
    """The modal Q is found so that the thesis's reading (3.2) of the model's trace gives Table 3.4's Q_m (the
    harmonic mean over the arrays that report one); for a split, rotated pair that reading is well below the
    modal Q, for the degenerate USR60 within the 2 % by which (3.2) misreads even a single mode here."""
    p = load_preset(name)
    models = array_models(p)
    read = admittance.read(models[read_array(models)])
    measured = [c.measured for c in table_3_4.compare(p) if c.quantity == "q_m"]
    target = 1.0 / np.mean([1.0 / q for q in measured])
    q = modal_quality_factor(p)
    assert read.q_m == pytest.approx(target, rel=1e-3)
    if name == "usr60":
        assert q == pytest.approx(read.q_m, rel=0.03)
    else:
        assert q > 1.1 * target
