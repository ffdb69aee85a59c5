"""Short routes the whole-graph tests fly, built from the 60 s route of ``short_configs``."""

from pathlib import Path

CONFIG = Path(__file__).resolve().parents[1] / 'config'


def write_twelve_second_route(short_configs: dict[str, Path], directory: Path, *,
                              disturbed: bool) -> Path:
    """
    Write a 12 s route (8 s spiral, 4 s helix) in a 2 m cage into ``directory``; return it.

    Tests on the wall clock or through faults fly it: a whole trial in seconds. With
    ``disturbed`` the simulator and controller files are the 60 s route's (the disturbance
    from t = 0), otherwise the shipped ones (from 100 s: none on this route).
    """
    directory.mkdir(parents=True, exist_ok=True)
    guidance = short_configs['guidance'].read_text()
    for old, new in (('spiral_duration: 20.0', 'spiral_duration: 8.0'),
                     ('helix_duration: 40.0', 'helix_duration: 4.0'),
                     ('cage_radius: 9.7', 'cage_radius: 2.0')):
        assert old in guidance
        guidance = guidance.replace(old, new)
    (directory / 'larc_guidance.yaml').write_text(guidance)
    source = short_configs['dir'] if disturbed else CONFIG
    for name in ('auv_sim.yaml', 'larc_dynamics_ctrl.yaml'):
        (directory / name).write_text((source / name).read_text())
    return directory
