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


def edited(text: str, *edits: tuple[str, str]) -> str:
    """Return ``text`` with each ``(old, new)`` replaced; each ``old`` must occur once."""
    for old, new in edits:
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    return text


def write_noisy_thirty_second_route(directory: Path) -> dict[str, Path]:
    """
    Write the parameter files of a 30 s route (10 s spiral, 20 s helix) into ``directory``.

    The simulator adds odometry noise and the disturbance from t = 0; the controller file is
    the shipped one. Returns the files by ``guidance``, ``sim`` and ``controller``.
    """
    guidance = edited((CONFIG / 'larc_guidance.yaml').read_text(),
                      ('spiral_duration: 150.0', 'spiral_duration: 10.0'),
                      ('helix_duration: 450.0', 'helix_duration: 20.0'),
                      ('depth_span: 19.55', 'depth_span: 0.87'))
    sim = edited((CONFIG / 'auv_sim.yaml').read_text(), ('onset: 100.0', 'onset: 0.0'),
                 ('enabled: false', 'enabled: true'), ('seed: 0\n      position_std: 0.0',
                                                       'seed: 5\n      position_std: 0.02'),
                 ('attitude_std: 0.0', 'attitude_std: 0.004'),
                 ('linear_velocity_std: 0.0', 'linear_velocity_std: 0.01'),
                 ('angular_velocity_std: 0.0', 'angular_velocity_std: 0.004'))
    paths = {'guidance': directory / 'larc_guidance.yaml', 'sim': directory / 'auv_sim.yaml',
             'controller': directory / 'larc_dynamics_ctrl.yaml'}
    paths['guidance'].write_text(guidance)
    paths['sim'].write_text(sim)
    paths['controller'].write_text((CONFIG / 'larc_dynamics_ctrl.yaml').read_text())
    return paths
