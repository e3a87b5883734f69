"""Route geometry and the frame loads of a curved beam against closed forms."""
import numpy as np
import pytest

from monorail_exu.config.vehicle import load_vehicle
from monorail_exu.inputs.route import Route, relative_points
from monorail_exu.model.frame_loads import body_frame_loads, frame_kinematics, frame_load_table

R, E = 300.0, 0.06
ROUTE = [{"type": "straight", "length_m": 50.0}, {"type": "transition", "length_m": 40.0},
         {"type": "curve", "length_m": 200.0, "radius_m": R, "superelevation": E},
         {"type": "transition", "length_m": 60.0},
         {"type": "curve", "length_m": 100.0, "radius_m": -150.0, "superelevation": 0.1}]


def test_curvature_cant_and_heading_per_segment():
    route = Route(ROUTE)
    g = route.geometry(np.array([-10.0, 25.0, 70.0, 150.0, 320.0, 400.0, 1000.0]))
    np.testing.assert_allclose(g["kappa"], [0, 0, 0.5 / R, 1 / R, (1 / R - 1 / 150) / 2, -1 / 150, 0], atol=1e-15)
    np.testing.assert_allclose(np.tan(g["phi"]), [0, 0, E / 2, E, (E - 0.1) / 2, -0.1, 0], atol=1e-15)
    np.testing.assert_allclose(g["dphi"][2], E / 40 / (1 + (E / 2) ** 2), rtol=1e-12)
    # heading: clothoid 40 m from 0 to 1/R (40 / (2 R)), then the arc
    assert g["psi"][3] == pytest.approx(40 / (2 * R) + 60 / R, rel=1e-12)


def test_arc_position_is_the_circle():
    route = Route([{"type": "curve", "length_m": 500.0, "radius_m": R, "superelevation": E}])
    s = np.linspace(0, 500, 11)
    g = route.geometry(s)
    np.testing.assert_allclose(g["x"], R * np.sin(s / R), atol=1e-9)
    np.testing.assert_allclose(g["y"], R * (1 - np.cos(s / R)), atol=1e-9)


def test_clothoid_position_matches_fine_integration():
    route = Route(ROUTE)
    s = np.linspace(-20, 500, 52001)
    g = route.geometry(s)
    mid = 0.5 * (g["psi"][1:] + g["psi"][:-1])
    x = g["x"][0] + np.concatenate([[0], np.cumsum(np.cos(mid) * np.diff(s))])
    y = np.concatenate([[0], np.cumsum(np.sin(mid) * np.diff(s))])
    assert np.max(np.abs(x - g["x"])) < 1e-6 and np.max(np.abs(y - g["y"])) < 1e-6


def test_a_point_ahead_on_a_canted_curve_seen_from_the_frame_here():
    """The beam's centre 4.8 m ahead, seen from the track frame here: the circle's offset
    R (1 - cos(x / R)) toward the centre, split by the cant into y (cos phi) and z (sin phi)."""
    route = Route([{"type": "curve", "length_m": 500.0, "radius_m": R, "superelevation": E}])
    x = 4.8
    p = relative_points(route, np.array([100.0]), np.array([100.0 + x]), np.zeros(3))[0]
    phi = np.arctan(E)
    offset = R * (1 - np.cos(x / R))
    np.testing.assert_allclose(p, [R * np.sin(x / R), offset * np.cos(phi), offset * np.sin(phi)], atol=1e-12)
    assert offset == pytest.approx(x * x / (2 * R), rel=1e-4)


def test_no_loads_on_a_straight_route():
    vehicle = load_vehicle()
    route = Route([{"type": "straight", "length_m": 100.0}])
    table = frame_load_table(vehicle, route, np.linspace(0, 200, 101), 16.0, 0.0, 0.002)
    assert np.all(table == 0.0)


def test_steady_curve_loads_are_newton_in_the_canted_frame():
    """Lateral m (g sin phi - v^2 kappa cos phi), normal -m (g cos phi + v^2 kappa sin phi) + m g on top of
    the weight; the connectors' chord forces cancel over the three bodies."""
    vehicle = load_vehicle()
    route = Route([{"type": "curve", "length_m": 2000.0, "radius_m": R, "superelevation": E}])
    v, phi, g = 20.0, np.arctan(E), vehicle.gravity
    s = 500.0 + v * 0.002 * np.arange(50)
    cb = vehicle.car_body
    one = body_frame_loads(frame_kinematics(route, s, v, 0.0, 0.002), cb.mass, cb.inertia, cb.cog_height, g)[10]
    lateral = cb.mass * (g * np.sin(phi) - v * v / R * np.cos(phi))
    normal = -cb.mass * (g * np.cos(phi) + v * v / R * np.sin(phi)) + cb.mass * g
    # the CoG 1.6 m above the frame origin runs on a circle smaller by h sin(phi): 3e-4 of the lateral term
    assert one[1] == pytest.approx(lateral, rel=1e-3)
    assert one[2] == pytest.approx(normal, rel=1e-3)
    # torque: -omega x I omega, omega = v kappa (0, -sin phi, cos phi)
    w_y, w_z = -v / R * np.sin(phi), v / R * np.cos(phi)
    np.testing.assert_allclose(one[3:], [-w_y * w_z * (cb.inertia[2] - cb.inertia[1]), 0.0, 0.0], atol=1e-9)
    table = frame_load_table(vehicle, route, s, v, 0.0, 0.002)[10]
    m = vehicle.total_mass
    total = table[1] + table[7] + table[13]
    assert total == pytest.approx(m * (g * np.sin(phi) - v * v / R * np.cos(phi)), rel=1e-3)
    # the chord: each air spring pulls the car body inward by k_y x_b^2 / (2 R) cos(phi)
    a = vehicle.air_spring
    chord = 4 * a.lateral_stiffness * (vehicle.bogie.spacing / 2) ** 2 / (2 * R) * np.cos(phi)
    assert table[1] - one[1] == pytest.approx(chord, rel=0.01)


def test_longitudinal_acceleration_enters_as_minus_m_a():
    vehicle = load_vehicle()
    route = Route([{"type": "curve", "length_m": 2000.0, "radius_m": R, "superelevation": E}])
    s = np.linspace(100, 101, 5)
    cb = vehicle.car_body
    with_a = body_frame_loads(frame_kinematics(route, s, 10.0, 0.5, 0.002), cb.mass, cb.inertia, 1.6, 9.81)
    assert with_a[2, 0] == pytest.approx(-cb.mass * 0.5, rel=1e-12)
