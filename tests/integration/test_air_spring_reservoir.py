"""The reservoir air spring (``air_spring.model: reservoir``): its Exudyn branch under a
forced harmonic motion against the closed-form three-element model; the linear path and
the time-domain one-bogie rig against the closed-form two-degree-of-freedom rig with that
spring."""
import exudyn as exu
import numpy as np
import pytest
from exudyn.itemInterface import (
    MarkerNodeCoordinate,
    NodePointGround,
    NodeRigidBodyRxyz,
    ObjectConnectorCoordinate,
    ObjectConnectorCoordinateSpringDamper,
    SensorObject,
)

from monorail_exu.analysis.lines import line_amplitude
from monorail_exu.config.case import load_case
from monorail_exu.linear.system import LinearSystem
from monorail_exu.model.air_spring import add_reservoir_branches, dynamic_stiffness
from monorail_exu.model.from_case import model_for_case
from monorail_exu.model.layout import bogie_cogs, carbody_cog
from monorail_exu.model.linearize import coordinate_labels
from monorail_exu.model.solver import SolverSettings, simulation_settings
from monorail_exu.simulation.run import simulate_run
from tests.conftest import CASES, short

RESERVOIR = {"overrides.air_spring.model": "reservoir"}


def forced_dynamic_stiffness(vehicle, f_hz: float, amplitude: float = 1e-3, step: float = 2.5e-4) -> complex:
    """Complex force per displacement of one air spring from an Exudyn time integration.

    Car body fixed, both bogie frames driven vertically by X sin(omega t) (prescribed
    coordinates, every other coordinate fixed); each bogie carries its two springs'
    parallel stiffness and damper (a coordinate spring-damper) and the reservoir
    branches of :func:`add_reservoir_branches`. The prescribing constraints' forces,
    fitted over the last whole periods (after the branch has settled), divided by the
    four springs.
    """
    a = vehicle.air_spring
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ground = mbs.AddNode(NodePointGround())
    m_ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
    nodes = [mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=[*p, 0.0, 0.0, 0.0]))
             for p in [carbody_cog(vehicle), *bogie_cogs(vehicle)]]
    w = 2 * np.pi * f_hz
    drives = []
    for i, node in enumerate(nodes):
        for k in range(6):
            m = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=k))
            if i > 0 and k == 2:
                mbs.AddObject(ObjectConnectorCoordinateSpringDamper(
                    markerNumbers=[m_ground, m], stiffness=2 * a.vertical_stiffness, damping=2 * a.vertical_damping))
                drive = mbs.AddObject(ObjectConnectorCoordinate(
                    markerNumbers=[m_ground, m],
                    offsetUserFunction=lambda mbs_, t, item, offset: amplitude * np.sin(w * t)))
                drives.append(mbs.AddSensor(SensorObject(objectNumber=drive, storeInternal=True,
                                                         outputVariableType=exu.OutputVariableType.Force)))
            else:
                mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[m_ground, m]))
    add_reservoir_branches(mbs, vehicle, nodes[0], nodes[1:], None)
    mbs.Assemble()
    periods = max(2, int(np.ceil(1.0 * f_hz)))
    settle = 1.0
    end = settle + periods / f_hz
    ss = simulation_settings(SolverSettings(step_s=step), end)
    exu.SolveDynamic(mbs, ss)
    data = [np.asarray(mbs.GetSensorStoredData(s)) for s in drives]
    t = data[0][:, 0]
    force = sum(d[:, 1] for d in data) / 4.0
    keep = t > end - periods / f_hz + 0.5 * step
    basis = np.column_stack([np.sin(w * t[keep]), np.cos(w * t[keep])])
    (s_coef, c_coef), *_ = np.linalg.lstsq(basis, force[keep], rcond=None)
    # F = Re(K X exp(i w t)) with X = -i amplitude (X sin wt): F = Re(K) X sin + Im(K) X cos
    k = complex(s_coef, c_coef) / amplitude
    return k if k.real > 0 else -k


@pytest.fixture(scope="module")
def reservoir_case():
    return load_case(CASES / "chongqing_oor.yaml").with_overrides(RESERVOIR)


@pytest.mark.parametrize("f_hz", [0.2, 0.5, 1.0, 1.5, 3.0, 5.6, 10.0, 20.0])
def test_forced_dynamic_stiffness_equals_the_three_element_model(reservoir_case, f_hz):
    v = reservoir_case.vehicle
    a = v.air_spring
    k_sim = forced_dynamic_stiffness(v, f_hz)
    k_ref = dynamic_stiffness(f_hz, a.vertical_stiffness, a.reservoir.stiffness_ratio,
                              a.reservoir.max_loss_frequency_hz, a.vertical_damping)
    assert abs(k_sim) == pytest.approx(abs(k_ref), rel=0.01)
    assert np.angle(k_sim) == pytest.approx(np.angle(k_ref), rel=0.01)


def test_closed_form_has_the_requested_static_stiffness_ratio_and_loss_peak():
    k0, r, f_max = 4e5, 2.5, 1.5
    f = np.linspace(0.05, 20.0, 40000)
    k = dynamic_stiffness(f, k0, r, f_max)
    assert dynamic_stiffness(1e-6, k0, r, f_max).real == pytest.approx(k0, rel=1e-9)
    assert dynamic_stiffness(1e6, k0, r, f_max).real == pytest.approx(r * k0, rel=1e-6)
    assert f[np.argmax(np.angle(k))] == pytest.approx(f_max, abs=1e-3)
    assert np.tan(np.angle(k)).max() == pytest.approx((r - 1) / (2 * np.sqrt(r)), rel=1e-6)


def rig_accelerations(case, f_hz, spring_stiffness):
    """Car body and bogie acceleration per m of in-phase input under the driving tyres:
    car body on the bogie's two air springs (complex stiffness each), bogie on its four
    driving tyres plus the vertical slip damping C_alpha / v of its side tyres."""
    v = case.vehicle
    speed = case.run.speeds_kmh[0] / 3.6
    m_c, m_b = v.car_body.mass, v.bogie.mass
    k_s = 2 * spring_stiffness
    k_t, c_t = 4 * v.driving_tyre.vertical_stiffness, 4 * v.driving_tyre.vertical_damping
    c_g = (4 * v.guide_tyre.cornering_stiffness + 2 * v.stabilizing_tyre.cornering_stiffness) / speed
    s = 2j * np.pi * f_hz
    A = np.array([[m_c * s * s + k_s, -k_s], [-k_s, m_b * s * s + (c_t + c_g) * s + k_s + k_t]])
    return np.linalg.solve(A, [0.0, k_t + c_t * s]) * s * s


@pytest.mark.parametrize("method", ["modal", "direct"])
def test_linear_path_equals_the_two_dof_rig_with_the_three_element_spring(method):
    case = load_case(CASES / "rig_one_bogie.yaml").with_overrides(RESERVOIR)
    a = case.vehicle.air_spring
    system = LinearSystem(case, case.run.speeds_kmh[0], channels=["carbody_front_z", "bogie_front_z"],
                          method=method)
    assert [lab for lab in system.linear.labels if lab.endswith("_reservoir")] == [
        "air_spring_front_left_reservoir", "air_spring_front_right_reservoir"]
    gains = np.zeros((len(system.tyre_names), 1))
    gains[system.driving, 0] = 1.0
    f = np.array([0.2, 0.5, 1.0, 2.0, 5.6, 10.0, 20.0])
    H = system.pattern_transfer(f, gains)[:, :, 0]
    for i, fi in enumerate(f):
        k = dynamic_stiffness(fi, a.vertical_stiffness, a.reservoir.stiffness_ratio,
                              a.reservoir.max_loss_frequency_hz, a.vertical_damping)
        ref = rig_accelerations(case, fi, k)
        # the 2-DOF model leaves out the rig's rotations and the tyre layout's couplings:
        # 0.4 % at 5.6 Hz with or without the reservoir
        np.testing.assert_allclose(np.abs(H[i] / ref - 1), 0.0, atol=0.006)


def test_internal_coordinates_are_labelled_and_kelvin_voigt_has_none(reservoir_case):
    labels = coordinate_labels(model_for_case(reservoir_case, 60.0))
    assert all(labels)
    assert sum(lab.endswith("_reservoir") for lab in labels) == 4
    plain = load_case(CASES / "chongqing_oor.yaml")
    assert model_for_case(plain, 60.0).reservoir is None
    assert not any(lab.endswith("_reservoir") for lab in coordinate_labels(model_for_case(plain, 60.0)))


@pytest.fixture(scope="module")
def reservoir_rig():
    case = load_case(CASES / "rig_one_bogie.yaml").with_overrides(RESERVOIR)
    return case, simulate_run(case, case.run.speeds_kmh[0])


@pytest.mark.parametrize("f_hz", [1.0, 2.0, 5.6, 10.0, 20.0])
def test_time_domain_rig_equals_the_two_dof_rig_with_the_three_element_spring(reservoir_rig, f_hz):
    case, result = reservoir_rig
    r = result.response
    a = case.vehicle.air_spring
    k = dynamic_stiffness(f_hz, a.vertical_stiffness, a.reservoir.stiffness_ratio,
                          a.reservoir.max_loss_frequency_hz, a.vertical_damping)
    car, bogie = np.abs(rig_accelerations(case, f_hz, k)) * case.track.shaker.amplitude_mm * 1e-3
    assert line_amplitude(r["carbody_front_z"], r.sample_rate_hz, f_hz) == pytest.approx(car, rel=0.01)
    assert line_amplitude(r["bogie_front_z"], r.sample_rate_hz, f_hz) == pytest.approx(bogie, rel=0.01)


@pytest.mark.parametrize("bending", [False, True])
def test_reservoir_vehicle_starts_at_rest_and_its_modal_sweep_equals_the_direct_one(bending):
    """On a smooth beam nothing moves (the branches carry no static load, the static
    solver places every internal coordinate); with the car-body bending mode the branch
    couples to it, and the modal and direct linear sweeps agree."""
    changes = {**RESERVOIR, "overrides.car_body.bending.enabled": bending}
    case = load_case(CASES / "chongqing_baseline.yaml", short({"track.scale": 0.0}, run_in=0.0)).with_overrides(changes)
    result = simulate_run(case, 60.0)
    for name, x in result.response.channels.items():
        assert np.max(np.abs(x)) < 1e-6, name
    f = np.array([1.0, 5.6, 9.0, 20.0])
    modal = LinearSystem(case, 60.0, channels=["carbody_front_z", "carbody_centre_z"]).transfer(f)
    direct = LinearSystem(case, 60.0, channels=["carbody_front_z", "carbody_centre_z"], method="direct").transfer(f)
    np.testing.assert_allclose(modal, direct, rtol=0, atol=1e-9 * np.abs(direct).max())
