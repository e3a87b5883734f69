"""Slip relaxation of the tyres: the first-order lag 1 / (1 + i omega sigma / v) of the
slip force, in the time integration and in the linear model."""
import exudyn as exu
import numpy as np
import pytest
from exudyn.itemInterface import LoadCoordinate, MarkerNodeCoordinate, NodeGenericODE2, ObjectGenericODE2, SensorNode

from monorail_exu.config.case import load_case
from monorail_exu.config.vehicle import load_vehicle
from monorail_exu.model.from_case import model_for_case
from monorail_exu.model.layout import tyre_layout
from monorail_exu.model.linearize import linearize
from monorail_exu.model.solver import SolverSettings, simulation_settings
from monorail_exu.model.tyres import RollingTyreSet
from tests.conftest import CASES

V = 60 / 3.6
STEP = 0.002


def guide_tyre(sigma: float) -> RollingTyreSet:
    """One guide tyre of the reference vehicle on a one-bogie rig (bogie centre at the origin)."""
    spec = next(t for t in tyre_layout(load_vehicle()) if t.kind == "guide")
    spec.bogie, spec.relaxation_length = 0, sigma
    return RollingTyreSet([spec], 1, np.zeros((1, 3)), V)


def harmonic_amplitude(t, y, f):
    """Complex amplitude Y of y = Re(Y exp(i 2 pi f t)) + c by least squares."""
    w = 2 * np.pi * f
    A = np.column_stack([np.cos(w * t), -np.sin(w * t), np.ones_like(t)])
    a, b, _ = np.linalg.lstsq(A, y, rcond=None)[0]
    return a + 1j * b


def rig_slip_force(tyres: RollingTyreSet, f: float, z0: float = 1e-3):
    """Vertical motion z0 sin(omega t) of a very heavy bogie under the tyre (implicit
    generalized-alpha, the tyre element's K and C with its lag state as in the vehicle model);
    returns the complex amplitudes of the tyre's vertical force and of the bogie's velocity."""
    mass = 1e9   # the tyre's forces change the motion by < 1e-6
    w = 2 * np.pi * f
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    n_b = mbs.AddNode(NodeGenericODE2(referenceCoordinates=[0.0] * 6, initialCoordinates=[0.0] * 6,
                                      initialCoordinates_t=[0, 0, z0 * w, 0, 0, 0], numberOfODE2Coordinates=6))
    n_l = mbs.AddNode(NodeGenericODE2(referenceCoordinates=[0.0] * tyres.n_lag,
                                      initialCoordinates=[0.0] * tyres.n_lag,
                                      initialCoordinates_t=[0.0] * tyres.n_lag, numberOfODE2Coordinates=tyres.n_lag))
    K, C = tyres.linearization()
    M = np.zeros_like(K)
    M[:6, :6] = np.eye(6) * mass
    mbs.AddObject(ObjectGenericODE2(nodeNumbers=[n_b, n_l], massMatrix=M, stiffnessMatrix=K, dampingMatrix=C,
                                    forceVector=[0.0] * tyres.n_q))
    marker = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n_b, coordinate=2))
    mbs.AddLoad(LoadCoordinate(markerNumber=marker, load=0.0,
                               loadUserFunction=lambda mbs_, t, load: -mass * w * w * z0 * np.sin(w * t)))
    sensors = [mbs.AddSensor(SensorNode(nodeNumber=n, outputVariableType=ov, storeInternal=True, writeToFile=False))
               for n, ov in ((n_b, exu.OutputVariableType.Coordinates), (n_b, exu.OutputVariableType.Coordinates_t),
                             (n_l, exu.OutputVariableType.Coordinates))]
    mbs.Assemble()
    periods = max(4, int(np.ceil(f * 1.0)))
    ss = simulation_settings(SolverSettings(STEP), 2 * periods / f)
    ss.timeIntegration.generalizedAlpha.computeInitialAccelerations = False
    exu.SolveDynamic(mbs, ss, solverType=exu.DynamicSolverType.GeneralizedAlpha, showHints=False)
    q_b, qd_b, e = (np.asarray(mbs.GetSensorStoredData(s)) for s in sensors)
    t = q_b[:, 0]
    keep = t >= periods / f - 1e-9          # the lag's transient (tau = sigma / v < 0.05 s) is gone
    q = np.hstack([q_b[:, 1:], e[:, 1:]])
    qd = np.hstack([qd_b[:, 1:], np.zeros_like(e[:, 1:])])
    force_z = -(q @ K[2] + qd @ C[2])       # the element's vertical force on the bogie
    return harmonic_amplitude(t[keep], force_z[keep], f), harmonic_amplitude(t[keep], qd_b[keep, 3], f)


@pytest.mark.parametrize("sigma, f", [(0.3, 2.0), (0.3, 5.6), (0.5, 5.6), (0.5, 12.0)])
def test_time_domain_slip_force_lags_first_order(sigma, f):
    """F / F_steady = 1 / (1 + i omega sigma / v), F_steady = -C_alpha z' / v, within 1 % (complex)."""
    tyres = guide_tyre(sigma)
    force, velocity = rig_slip_force(tyres, f)
    steady = -tyres.c_alpha[0] / V * velocity
    expected = 1.0 / (1.0 + 1j * 2 * np.pi * f * sigma / V)
    ratio = force / steady
    assert abs(ratio / expected - 1.0) < 0.01, (ratio, expected)


def test_without_relaxation_the_rig_gives_the_instantaneous_slip_damping():
    tyres = guide_tyre(0.0)
    assert tyres.n_lag == 0
    K, C = tyres.linearization()
    assert C[2, 2] == pytest.approx(tyres.c_alpha[0] / V, rel=1e-6)


@pytest.mark.parametrize("speed_kmh", [40.0, 70.0])
def test_linear_model_carries_the_lag(speed_kmh):
    """The vehicle's linear model: under a prescribed bounce of the front bogie, each relaxed
    side tyre's lag row gives F / F_steady = 1 / (1 + i omega sigma / v) (1e-6) and the
    instantaneous slip damping is gone from the bogie's bounce row."""
    sigma = 0.4
    case = load_case(CASES / "chongqing_oor.yaml", {"overrides.guide_tyre.relaxation_length": sigma,
                                                     "overrides.stabilizing_tyre.relaxation_length": sigma})
    model = model_for_case(case, speed_kmh)
    lin = linearize(model)
    v = speed_kmh / 3.6
    z = [i for i, name in enumerate(lin.labels) if name.startswith("lag_")]
    bounce = lin.labels.index("bogie_front_bounce")
    assert len(z) == 12 and np.all(np.diag(lin.M)[z] == 0.0)
    tyres = model.tyres
    for f in (1.0, 5.6, 15.0):
        iw = 2j * np.pi * f
        q = np.zeros(len(lin.labels), dtype=complex)
        q[bounce] = 1.0
        rows = np.ix_(z, z)
        e = np.linalg.solve(iw * lin.C[rows] + lin.K[rows], -(lin.K[z] + iw * lin.C[z]) @ q)
        lat = list(tyres.lag_lat)
        front = [k for k, i in enumerate(lat) if tyres.tyres[i].bogie == 0]
        force = -tyres.c_alpha[np.array(lat)[front]] * e[front] / sigma
        steady = -tyres.c_alpha[np.array(lat)[front]] * iw / v
        np.testing.assert_allclose(force / steady, 1.0 / (1.0 + iw * sigma / v), rtol=1e-6)
    base = linearize(model_for_case(load_case(CASES / "chongqing_oor.yaml"), speed_kmh))
    side = sum(t.cornering_stiffness for t in tyres.tyres if t.kind != "driving" and t.bogie == 0) / v
    assert base.C[bounce, bounce] - lin.C[bounce, bounce] == pytest.approx(side, rel=1e-5)   # central differences


@pytest.mark.parametrize("speed_kmh", [40.0, 60.0])
def test_vehicle_time_domain_agrees_with_linear_path_with_relaxation(speed_kmh):
    """All tyres relaxed (sigma = 0.5 m), 6 mm in-phase runout on a smooth beam: the line
    amplitudes of the time integration and of the linear path agree within 3 % (without
    relaxation they agree within 2 %, the generalized-alpha and run-in error)."""
    from monorail_exu.analysis.lines import line_amplitude
    from monorail_exu.linear.path import _metrics
    from monorail_exu.linear.system import LinearSystem
    from monorail_exu.simulation.run import simulate_run
    from tests.conftest import short

    changes = short({"track.scale": 0.0, **{f"overrides.{k}_tyre.relaxation_length": 0.5
                                            for k in ("driving", "guide", "stabilizing")}}, duration=10.0)
    case = load_case(CASES / "chongqing_oor.yaml", changes)
    channels = ["carbody_front_z", "carbody_front_x", "bogie_front_z", "bogie_front_x"]
    linear = _metrics(case, LinearSystem(case, speed_kmh, channels))
    run = simulate_run(case, speed_kmh)
    for ch in channels:
        measured = line_amplitude(run.response[ch], 200.0, linear["oor_frequency_hz"])
        assert measured == pytest.approx(linear[f"{ch}.oor_amplitude"], rel=0.03), ch


def relaxed_case(sigma=0.4):
    return load_case(CASES / "chongqing_oor.yaml", {f"overrides.{k}_tyre.relaxation_length": sigma
                                                     for k in ("driving", "guide", "stabilizing")})


def test_modal_sweep_with_lag_states_equals_direct_solve():
    from monorail_exu.linear.system import LinearSystem

    channels = ["carbody_front_z", "bogie_rear_z", "carbody_front_x"]
    f = np.array([0.7, 1.3, 3.7, 5.6, 17.0])
    modal = LinearSystem(relaxed_case(), 55.0, channels)
    direct = LinearSystem(relaxed_case(), 55.0, channels, method="direct")
    assert modal.method == "modal" and direct.method == "direct"
    H = direct.transfer(f)
    np.testing.assert_allclose(modal.transfer(f), H, rtol=1e-7, atol=1e-10 * np.abs(H).max())


def test_eigenvalues_with_lag_states_solve_the_characteristic_equation():
    """Every eigenvalue of the first-order form with massless coordinates makes
    lambda^2 M + lambda C + K singular (smallest singular value < 1e-9 of the largest)."""
    from monorail_exu.linear.modes import first_order_eig, modes

    lin = linearize(model_for_case(relaxed_case(), 60.0))
    lam, _, Minv = first_order_eig(lin)
    assert Minv is None and lam.size == 2 * lin.M.shape[0] - np.count_nonzero(np.diag(lin.M) == 0)
    for s in lam[np.abs(lam) > 1.0]:
        sv = np.linalg.svd(s * s * lin.M + s * lin.C + lin.K, compute_uv=False)
        assert sv[-1] < 1e-9 * sv[0], s
    labels = [m.label for m in modes(lin)]
    assert "bogie_front_bounce" in labels and not any(x.startswith("lag_") for x in labels)


def test_a_vanishing_relaxation_length_tends_to_the_instantaneous_law():
    """sigma -> 0 against sigma = 0 (no lag state at all) in the linear path: the transfer
    converges to it at first order in omega sigma / v (the lag 1 - i omega sigma / v + ...)."""
    from monorail_exu.linear.system import LinearSystem

    f = np.array([1.2, 5.6, 20.0])
    channels = ["carbody_front_z", "bogie_front_z", "bogie_front_x"]
    H0 = LinearSystem(load_case(CASES / "chongqing_oor.yaml"), 60.0, channels).transfer(f)
    err = {s: np.abs(LinearSystem(relaxed_case(s), 60.0, channels).transfer(f) - H0).max() / np.abs(H0).max()
           for s in (1e-3, 1e-4)}
    assert err[1e-4] < 1e-4
    assert 9.0 < err[1e-3] / err[1e-4] < 11.0
