"""Longitudinal slip kinematics of the driving tyres against closed forms: the
out-of-round radius in the hub-to-contact distance (method 2) and the effective
rolling radius gain."""
import numpy as np
import pytest

from monorail_exu.config.vehicle import load_vehicle
from monorail_exu.model.layout import bogie_cogs, tyre_layout
from monorail_exu.model.tyres import RollingTyreSet

V = 60 / 3.6


def tyre_set(gain=1.0):
    v = load_vehicle(overrides={"driving_tyre.effective_radius_gain": gain} if gain != 1.0 else None)
    return RollingTyreSet(tyre_layout(v), 2, bogie_cogs(v), V)


def front_driving(t):
    return np.flatnonzero((t.kind == "driving") & np.array([x.bogie == 0 for x in t.tyres]))


@pytest.mark.parametrize("order", [1, 3])
def test_rigid_out_of_round_wheel_contact_speed(order):
    """A rigid wheel with radius R + e cos(n theta) spinning at the constant omega = v / (R - delta0),
    its hub following the radius (deflection constant): the contact point slips by
    v_sx = v - omega (R(theta) - delta0) = -omega e cos(n theta), so f_x = C_slip omega e cos(n theta) / v."""
    t = tyre_set()
    e = 0.2e-3
    front = front_driving(t)
    omega = V / t.r_roll[front[0]]
    for theta in np.linspace(0.0, 2 * np.pi, 9):
        q, qd = np.zeros(t.n_q), np.zeros(t.n_q)
        dR, dRd = np.zeros(t.n), np.zeros(t.n)
        dR[front] = e * np.cos(order * theta)
        dRd[front] = -e * order * omega * np.sin(order * theta)
        q[2], qd[2] = dR[front[0]], dRd[front[0]]   # front bogie bounce: the hub rides on the radius
        f_n, _, f_x, delta = t.contact_forces(q, qd, np.zeros(t.n), np.zeros(t.n), dR, dRd)
        assert np.allclose(delta[front], t.delta0[front], rtol=0, atol=1e-15)
        d = list(t.driving)
        fx_front = f_x[[d.index(i) for i in front]]
        expected = t.c_slip[front] * omega * e * np.cos(order * theta) / V
        assert np.allclose(fx_front, expected, rtol=1e-9, atol=1e-9 * t.c_slip[front[0]] * omega * e / V)


@pytest.mark.parametrize("gain", [0.0, 0.3, 1.0])
def test_effective_radius_gain(gain):
    """The hub 1 mm lower (deflection + 1 mm): R_e = R - delta0 - g 1 mm, v_sx = omega g 1 mm,
    f_x = -C_slip omega g 1 mm / v; the rolling circumference 2 pi (R - delta0) is unchanged."""
    t = tyre_set(gain)
    ref = tyre_set()
    assert np.array_equal(t.r_roll, ref.r_roll)
    front = front_driving(t)
    q, z = np.zeros(t.n_q), np.zeros(t.n_q)
    q[2] = -1e-3
    _, _, f_x, _ = t.contact_forces(q, z, np.zeros(t.n), np.zeros(t.n))
    omega = V / t.r_roll[front]
    d = list(t.driving)
    assert np.allclose(f_x[[d.index(i) for i in front]], -t.c_slip[front] * omega * gain * 1e-3 / V, rtol=1e-9,
                       atol=1e-6)


def test_radius_input_differs_from_surface_input_by_the_hub_to_contact_term():
    """Linearly, a radius deviation dR is a surface input minus its effect on the rolling
    radius: B_R - B = J_x^T C_slip omega / v per driving tyre (f_x = -C_slip v_sx / v with
    v_sx = ... + omega u for a surface input u and no dR term)."""
    t = tyre_set()
    B, Bd = t.input_matrices()
    BR, BdR = t.input_matrices(radius=True)
    expected = np.zeros_like(B)
    for i in t.driving:
        expected[:, i] = t.J_x[i] * t.c_slip[i] * (V / t.r_roll[i]) / V
    np.testing.assert_allclose(BR - B, expected, rtol=1e-6, atol=1e-6 * np.abs(B).max())
    np.testing.assert_allclose(BdR, Bd, rtol=1e-9, atol=1e-9 * np.abs(Bd).max())
