"""A gait written in Python (cfg.set_gait) equals the same law built in, to
1e-12 on the head trajectory, called once per body shape over the whole body."""
import numpy as np
import pytest

from conftest import EXAMPLES

# the spiral law of section IX.D with a twist wave: every component moves
LAW = {"gait.type": "spiral", "gait.alpha": [0.5, -0.4, 0.9], "gait.wavelength": 0.9,
       "gait.period": 1.1, "gait.t_start": 0.1, "gait.t_ramp": 0.9, "gait.k1_offset": 0.05,
       "gait.k1_amplitude": 0.2, "gait.k2_offset": 0.3, "gait.k3_offset": 0.4,
       "numerics.t_end": 3.0, "output.snapshots": [3.0]}


def spiral_law(X, t):
    """K, Kdot, Kddot of LAW at abscissas X, time t (numpy, eqs. 67-69)."""
    ti, tf = LAW["gait.t_start"], LAW["gait.t_ramp"]
    if t <= ti:
        h = (0.0, 0.0, 0.0)
    elif t >= tf:
        h = (1.0, 0.0, 0.0)
    else:
        D = tf - ti
        s = (t - ti) / D
        a = 2 * np.pi * s
        h = (s - np.sin(a) / (2 * np.pi), (1 - np.cos(a)) / D, 2 * np.pi * np.sin(a) / D ** 2)
    om = 2 * np.pi / LAW["gait.period"]
    ph = 2 * np.pi * X / LAW["gait.wavelength"] - om * t
    h1, h1d = np.sin(ph), -om * np.cos(ph)
    h1dd = -om * om * h1
    a1, a2, a3 = LAW["gait.alpha"]
    al = a1 * X * X + a2 * X + a3
    K, Kd, Kdd = (np.zeros((len(X), 3)) for _ in range(3))

    def product(c, f, fd, fdd):
        """Component c = h_o f with its time derivatives."""
        K[:, c] = h[0] * f
        Kd[:, c] = h[1] * f + h[0] * fd
        Kdd[:, c] = h[2] * f + 2 * h[1] * fd + h[0] * fdd

    k1a = LAW["gait.k1_amplitude"]
    product(0, LAW["gait.k1_offset"] + k1a * h1, k1a * h1d, k1a * h1dd)
    product(1, LAW["gait.k2_offset"] + 0 * X, 0 * X, 0 * X)
    product(2, al * h1 + LAW["gait.k3_offset"], al * h1d, al * h1dd)
    return K, Kd, Kdd


def test_python_gait_equals_built_in_law(anguilla):
    built = anguilla.run(anguilla.load(EXAMPLES[3], set=LAW))
    cfg = anguilla.load(EXAMPLES[3], set=LAW)
    calls = []

    def law(X, t):
        calls.append(len(X))
        return spiral_law(X, t)

    r = anguilla.run(cfg.set_gait(law))
    assert r.status == "ok" and built.status == "ok"
    # the body really swims: the law is not trivially zero
    assert np.ptp(built.head["x"]) > 0.01 and np.ptp(built.head["z"]) > 1e-3
    for c in ("x", "y", "z", "qw", "qx", "qy", "qz"):
        assert np.max(np.abs(r.head[c] - built.head[c])) <= 1e-12, c
    for c in ("K1", "K2", "K3"):  # the snapshots' imposed curvature
        assert np.max(np.abs(r.fields[c] - built.fields[c])) <= 1e-12, c
    # once per body shape, over every mesh point (2N - 1), never per node
    nodes = r.summary["nodes"]
    assert set(calls) == {2 * nodes - 1}
    assert len(calls) <= 5 * r.summary["steps"] + 10


def test_python_gait_in_a_simulation(anguilla):
    cfg = anguilla.load(EXAMPLES[3], set=LAW).set_gait(spiral_law)
    sim = anguilla.Simulation(cfg)
    sim.advance(1.0)
    built = anguilla.run(anguilla.load(EXAMPLES[3], set=LAW))
    i = int(np.argmin(np.abs(built.head["t"] - 1.0)))
    assert np.max(np.abs(sim.head["position"] - [built.head[c][i] for c in "xyz"])) <= 1e-12


def test_exception_in_the_gait_is_raised(anguilla):
    def bad(X, t):
        if t > 0.3:
            raise KeyError("the law broke")
        return spiral_law(X, t)

    cfg = anguilla.load(EXAMPLES[3], set=LAW).set_gait(bad)
    with pytest.raises(KeyError, match="the law broke"):
        anguilla.run(cfg)
    cfg.set_gait(spiral_law)  # and the configuration still works
    assert anguilla.run(cfg).status == "ok"


def test_wrong_shape_from_the_gait_is_raised(anguilla):
    cfg = anguilla.load(EXAMPLES[3], set=LAW).set_gait(lambda X, t: (X, X, X))
    with pytest.raises(ValueError):
        anguilla.run(cfg)
