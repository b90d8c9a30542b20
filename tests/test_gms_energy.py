"""GMS energy balance: the published slip law creates energy on slide -> creep -> reverse, within its bound."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from frictionlib.book.config import BookConfig
from frictionlib.friction import GMS, GMSParams
from frictionlib.friction.gms_energy import creation_bound, energy_balance

H = 1e-4
PARAMS = GMSParams(k=[4e4, 3e4, 2e4, 1e4], alpha=[0.1, 0.2, 0.3, 0.4], Fc=1.0, Fs=1.4, Vs=1e-3,
                   delta=2.0, C=50.0, sigma2=0.4)
FLAT = GMSParams(k=[4e4, 1e4], alpha=[0.7, 0.3], Fc=1.2, Fs=1.2, Vs=1e-3, delta=2.0, C=500.0, sigma2=0.1)
BOOK = BookConfig.load().results.identified_gms()


def half_cycle(direction, v_slide, d_slide, creep_fraction, t_creep):
    """Position increments of a slide at ``v_slide`` over ``d_slide`` then a creep at ``creep_fraction*v_slide``."""
    n = max(1, int(np.ceil(d_slide / (v_slide * H))))      # no step longer than v_slide * H
    slide = np.full(n, d_slide / n)
    creep = np.full(int(round(t_creep / H)), creep_fraction * v_slide * H)
    return direction * np.concatenate([slide, creep])


def closed(dx, repeats, v_return=5e-3):
    """Positions of ``repeats`` copies of the cycle ``dx`` closed by a slide back to its start at ``v_return``."""
    rest = -dx.sum()
    n = int(np.ceil(abs(rest) / (v_return * H)))
    back = np.full(n, rest / n) if n else np.zeros(0)
    dx = np.concatenate([dx, back])
    return np.concatenate([[0.0], np.cumsum(np.tile(dx, repeats))]), dx.size


def rounding(params):
    """What rounding can leave in a step's balance: a few ulp of the largest stored energy."""
    return 1e-12 * float(np.sum(params.alpha ** 2 / params.k)) * max(params.Fs, params.Fc) ** 2


def test_the_published_slip_law_creates_energy_on_a_closed_slide_creep_reverse_cycle():
    # slide 10 um at 20 mm/s (only the weakest element breaks), creep at 10 nm/s for 2 s, back at 20 mm/s
    forward = np.concatenate([half_cycle(1, 2e-2, 1e-5, 5e-7, 2.0)])
    back = half_cycle(-1, 2e-2, forward.sum(), 1.0, 0.0)
    x, n = closed(np.concatenate([forward, back]), 6)
    balance = energy_balance(GMS(BOOK), x, H)
    last = slice(5 * n, 6 * n)
    np.testing.assert_allclose(balance.stored[5 * n - 1], balance.stored[-1], rtol=1e-9)   # periodic state
    cycle = balance.work[last].sum()
    assert cycle < -1e-9          # energy out of a closed cycle: the published law is not passive ...
    assert balance.created[last].sum() > 100 * abs(cycle)   # ... the creep's loss outweighs the slide's dissipation
    assert balance.created[last].sum() <= 2 * creation_bound(GMS(BOOK))[0]   # ... and stays within its bound
    # the creation is in the creep (a slipping element loads faster than its spring), nowhere else
    creep = np.zeros(n, bool)
    start = int(round(1e-5 / (2e-2 * H)))
    creep[start:start + int(round(2.0 / H))] = True
    assert balance.created[last][~creep].sum() <= 1e-3 * balance.created[last][creep].sum()


def test_work_minus_stored_energy_is_the_dissipation_and_sticking_dissipates_nothing():
    x = 1e-6 * np.sin(np.linspace(0, 6 * np.pi, 3001))    # +-1 um: every element stays stuck
    b = energy_balance(GMS(PARAMS), x, H)
    np.testing.assert_allclose(np.cumsum(b.work) - b.stored, np.cumsum(b.net), atol=rounding(PARAMS) * x.size)
    elements = b.dissipated - PARAMS.sigma2 * np.diff(x) ** 2 / H
    assert np.abs(elements).max() <= rounding(PARAMS) and b.created.max() <= rounding(PARAMS)


segments = st.tuples(st.floats(1e-4, 2e-2), st.floats(1e-6, 8e-5), st.floats(1e-6, 0.5), st.floats(0.0, 0.4))


@settings(max_examples=40, deadline=None)
@given(st.lists(segments, min_size=2, max_size=6))
def test_a_flat_curve_dissipates_on_every_step_of_any_path(halves):
    # chapter 9's GMS has Fs == Fc: the capacity never changes, so no element can give energy out
    dx = np.concatenate([half_cycle((-1) ** i, *h) for i, h in enumerate(halves)])
    x, n = closed(dx, 2)
    for reading in ("clamp", "slip", "unclamped"):
        b = energy_balance(GMS(FLAT, reading), x, H)
        if reading != "slip":
            assert creation_bound(GMS(FLAT, reading))[0] == 0.0
            assert b.created.max() <= rounding(FLAT), reading
            assert b.work[n:].sum() >= -rounding(FLAT) * n, reading     # every closed cycle: >= 0


@settings(max_examples=40, deadline=None)
@given(st.lists(segments, min_size=2, max_size=6), st.sampled_from(["book", "test"]),
       st.sampled_from(["clamp", "unclamped"]))
def test_the_created_energy_stays_within_the_bound_per_slip_phase(halves, which, reading):
    params = BOOK if which == "book" else PARAMS
    model = GMS(params, reading)
    dx = np.concatenate([half_cycle((-1) ** i, *h) for i, h in enumerate(halves)])
    x, n = closed(dx, 2)
    b = energy_balance(model, x, H)
    phases = 2 * (len(halves) + 1)    # each half-cycle (and the return) slows monotonically: one rise of |s| each
    bound = creation_bound(model)[0]
    assert b.created.sum() <= phases * bound + rounding(params) * x.size
    assert b.work[n:].sum() >= -(len(halves) + 1) * bound - rounding(params) * n   # a closed cycle: within it


def test_the_bound_against_the_dissipation_of_a_cycle_that_slides():
    # a +-0.1 mm cycle at 5 mm/s with a 0.2 s creep at each end (every element slips): the created energy
    # is a small share of what the cycle dissipates
    forward = half_cycle(1, 5e-3, 1e-4, 1e-3, 0.2)
    back = half_cycle(-1, 5e-3, 2e-4, 1e-3, 0.2)
    x, n = closed(np.concatenate([forward, back, half_cycle(1, 5e-3, 1e-4, 1.0, 0.0)]), 3)
    b = energy_balance(GMS(BOOK), x, H)
    last = slice(2 * n, 3 * n)
    assert 0 < b.created[last].sum() <= 2 * creation_bound(GMS(BOOK))[0]
    assert b.created[last].sum() < 0.03 * b.dissipated[last].sum()     # 2.0 % here


def test_the_balance_refuses_what_it_does_not_cover():
    with pytest.raises(TypeError, match="model"):
        energy_balance("GMS", [0.0, 1e-6], H)
    damped = GMSParams(k=[1e4], alpha=[1.0], Fc=1.0, Fs=1.2, Vs=1e-3, delta=2.0, C=10.0, sigma1=[1.0])
    with pytest.raises(ValueError, match="sigma1"):
        energy_balance(GMS(damped), [0.0, 1e-6], H)
    with pytest.raises(ValueError, match="rows"):
        energy_balance(GMS([PARAMS, PARAMS]), [0.0, 1e-6], H)
    with pytest.raises(ValueError, match="x"):
        energy_balance(GMS(PARAMS), [0.0], H)
    with pytest.raises(ValueError, match="h"):
        energy_balance(GMS(PARAMS), [0.0, 1e-6], 0.0)
    with pytest.raises(ValueError, match="presliding range"):
        energy_balance(GMS(PARAMS), [0.0, 1e-4], H)
    with pytest.raises(TypeError, match="model"):
        creation_bound(PARAMS)
    with pytest.raises(ValueError, match="slip"):
        creation_bound(GMS(PARAMS, "slip"))


def test_the_slip_reading_has_no_per_phase_bound():
    # dragged against its force at 20 mm/s (C*alpha_i << k_i*v), an element gives out energy in proportion to
    # the distance: a longer reverse stroke after the same slow slide creates more than any per-phase bound
    created = []
    for stroke in (1e-5, 4e-5):
        dx = np.concatenate([half_cycle(1, 2e-4, 1e-4, 1.0, 0.0), half_cycle(-1, 2e-2, stroke, 1.0, 0.0)])
        created.append(energy_balance(GMS(PARAMS, "slip"), np.concatenate([[0.0], np.cumsum(dx)]), H).created.sum())
    assert created[1] > 2 * created[0] > 0


# --- the spring-limited slip law: the passive variant ---------------------------------------------

@settings(max_examples=40, deadline=None)
@given(st.lists(segments, min_size=2, max_size=6), st.sampled_from(["book", "test"]),
       st.sampled_from(["clamp", "unclamped"]))
def test_the_spring_limited_slip_law_dissipates_on_every_step_and_every_closed_cycle(halves, which, reading):
    params = BOOK if which == "book" else PARAMS
    model = GMS(params, reading, slip_law="spring-limited")
    assert creation_bound(model)[0] == 0.0
    dx = np.concatenate([half_cycle((-1) ** i, *h) for i, h in enumerate(halves)])
    x, n = closed(dx, 3)
    b = energy_balance(model, x, H)
    assert b.created.max() <= rounding(params)
    for c in range(3):
        assert b.work[c * n:(c + 1) * n].sum() >= -rounding(params) * n     # every closed cycle: >= 0


def test_the_spring_limited_law_removes_the_creation_of_the_slide_creep_reverse_cycle():
    forward = half_cycle(1, 2e-2, 1e-5, 5e-7, 2.0)
    x, n = closed(np.concatenate([forward, half_cycle(-1, 2e-2, forward.sum(), 1.0, 0.0)]), 6)
    published = energy_balance(GMS(BOOK), x, H)
    limited = energy_balance(GMS(BOOK, slip_law="spring-limited"), x, H)
    last = slice(5 * n, 6 * n)
    assert published.work[last].sum() < 0 < limited.work[last].sum()
    assert limited.created.max() <= rounding(BOOK)


def test_the_spring_limited_law_is_the_published_one_where_the_limit_does_not_bind():
    rng = np.random.default_rng(3)
    x = np.cumsum(rng.normal(0, 2e-7, 20_000))                   # an irregular path, reversals everywhere
    np.testing.assert_array_equal(GMS(FLAT, slip_law="spring-limited").drive(x, H), GMS(FLAT).drive(x, H))
    speeds = np.array([1e-4, 1e-3, 1e-2, -3e-3])                  # steady sliding: the relaxation has arrived
    xs = speeds[:, None] * H * np.arange(20_001)[None, :]
    np.testing.assert_allclose(GMS(PARAMS, slip_law="spring-limited").drive(xs, H)[:, -1],
                               PARAMS.steady_sliding(speeds), rtol=1e-12)
    assert GMS(PARAMS).slip_law == "published"
    with pytest.raises(ValueError, match="slip_law"):
        GMS(PARAMS, slip_law="passive")


def test_chapter_2s_energy_numbers_follow_from_the_balance():
    from frictionlib.book.ch02_friction_models import energy
    n = energy.energy_numbers(BOOK)
    assert n.bound == creation_bound(GMS(BOOK))[0]
    assert n.creep_net < 0 < n.creep_net_limited           # energy out of the closed cycle, and not with the limit
    assert abs(n.creep_net) < n.creep_created <= 2 * n.bound
    assert 0 < n.sliding_share < 0.03
    dx = energy.cycle([(1e-5, 1e-2), (-3e-5, 2e-2)])
    assert abs(dx.sum()) < 1e-18 and np.abs(dx).max() <= 2e-2 * energy.STEP * (1 + 1e-12)
