"""Guidance and trajectory-publisher parameter files."""

from pathlib import Path

from larc_common.params import (
    load_parameters,
    MissingParametersError,
    ParameterError,
    read_ros_parameter_file,
    resolve_parameters,
)
from larc_guidance.config import (
    build_gains,
    build_trajectory,
    GUIDANCE_NODE,
    GUIDANCE_SCHEMA,
    PUBLISHER_NODE,
    PUBLISHER_SCHEMA,
)
from larc_guidance.ffc_los import GuidanceGains
from larc_guidance.trajectory import NetCageSpiral, WaypointRoute
import pytest

CONFIG = Path(__file__).resolve().parents[3] / 'config' / 'larc_guidance.yaml'
SEED_ROUTE = {name: value
              for name, value in read_ros_parameter_file(CONFIG, PUBLISHER_NODE).items()
              if name.startswith('trajectory.')}


def test_both_nodes_read_the_seed_route_from_the_shared_section() -> None:
    publisher = load_parameters(PUBLISHER_SCHEMA, CONFIG, PUBLISHER_NODE)
    guidance = load_parameters(GUIDANCE_SCHEMA, CONFIG, GUIDANCE_NODE)
    assert build_trajectory(publisher).trajectory_id == NetCageSpiral().trajectory_id
    assert build_trajectory(guidance).trajectory_id == NetCageSpiral().trajectory_id
    assert build_gains(guidance) == GuidanceGains()
    assert publisher['rate'] == 100.0 and guidance['profile'] == ''


def test_another_cage_is_a_yaml_edit(tmp_path: Path) -> None:
    text = CONFIG.read_text().replace('cage_radius: 9.7', 'cage_radius: 15.0').replace(
        'depth_span: 19.55', 'depth_span: 30.0')
    path = tmp_path / 'big_cage.yaml'
    path.write_text(text)
    trajectory = build_trajectory(load_parameters(PUBLISHER_SCHEMA, path, PUBLISHER_NODE))
    assert trajectory == NetCageSpiral(cage_radius=15.0, depth_span=30.0)


def test_waypoint_route_from_parameters(tmp_path: Path) -> None:
    route = tmp_path / 'route.csv'
    route.write_text('t,x,y,z\n0,0,0,1\n10,10,1,1\n20,20,4,1\n30,30,9,1\n')
    trajectory = build_trajectory(resolve_parameters(PUBLISHER_SCHEMA, {
        'trajectory.kind': 'waypoints', 'trajectory.waypoints_file': str(route)},
        source='test'))
    assert isinstance(trajectory, WaypointRoute) and trajectory.duration == 30.0


@pytest.mark.parametrize('overrides, message', [
    ({'trajectory.kind': 'square'}, 'unknown; use one of'),
    ({'trajectory.kind': 'waypoints', 'trajectory.waypoints_file': ''},
     'waypoints_file is empty'),
    ({'trajectory.kind': 'waypoints', 'trajectory.waypoints_file': '/nonexistent.csv'},
     'cannot read route file'),
    ({'trajectory.helix_turn_rate': 0.0}, 'must be non-zero'),
])
def test_bad_trajectory_parameters_are_refused(overrides, message: str) -> None:
    with pytest.raises(ParameterError, match=message):
        build_trajectory(resolve_parameters(PUBLISHER_SCHEMA, {**SEED_ROUTE, **overrides},
                                            source='test'))


@pytest.mark.parametrize(('left_out', 'kind', 'missing'), [
    (['trajectory.cage_radius'], 'net_cage_spiral', ['trajectory.cage_radius']),
    (['trajectory.depth_span', 'trajectory.helix_duration'], 'net_cage_spiral',
     ['trajectory.depth_span', 'trajectory.helix_duration']),
    (['trajectory.kind'], None, ['trajectory.kind']),
    # A waypoint route needs its file, and none of the spiral's geometry.
    (['trajectory.waypoints_file', 'trajectory.cage_radius'], 'waypoints',
     ['trajectory.waypoints_file']),
])
def test_the_route_has_no_default_geometry(left_out: list[str], kind: str | None,
                                           missing: list[str]) -> None:
    given = {name: value for name, value in SEED_ROUTE.items() if name not in left_out}
    if kind is not None:
        given['trajectory.kind'] = kind
    with pytest.raises(MissingParametersError) as refused:
        resolve_parameters(PUBLISHER_SCHEMA, given, source='cage.yaml')
    assert refused.value.missing == {'cage.yaml': missing}


def test_bad_gains_are_refused() -> None:
    values = resolve_parameters(GUIDANCE_SCHEMA, {**SEED_ROUTE, 'gains.u_min': 3.0},
                                source='test')
    with pytest.raises(ParameterError, match='u_min'):
        build_gains(values)
