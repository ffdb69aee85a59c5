"""The plant's RK4 step compiled by numba: the interpreted plant's states, bit for bit."""

import random

from auv_sim_node import disturbance as disturbance_module
from auv_sim_node import plant as plant_module
from auv_sim_node.disturbance import CHANNELS, CompositeDisturbance, Sinusoid
from auv_sim_node.hydrodynamics import derive_vehicle_parameters
from auv_sim_node.plant import Plant
from larc_common import kernels
import pytest

VEHICLE = derive_vehicle_parameters()


@pytest.fixture
def restore_backend():
    """Put the interpreted kernels back after the test."""
    yield
    kernels.use('interpreted')


def _fly(backend: str, lag: float, delay: int) -> list[tuple[str, ...]]:
    """
    Fly 3 000 steps of random commands beyond the limits now and then; every step's bits.

    Thrust and yaw moment are drawn up to 1.5 times their limits; the pitch moment holds the
    pitch near level (the kinematics end at pi/2) but for a saturating kick every 50 steps.
    """
    kernels.use(backend)
    plant = Plant(VEHICLE, dt=0.01, actuator_time_constant=lag, command_delay_steps=delay,
                  disturbance=CompositeDisturbance(onset=0.5), nu0=(0.8, 0.0, 0.0, 0.0, 0.0))
    limits = VEHICLE.tau_max()
    rng = random.Random(11)
    log = []
    for k in range(3000):
        tau = [rng.uniform(-0.3, 1.5) * limits[0], rng.uniform(-0.2, 0.2) * limits[1],
               rng.uniform(-1.5, 1.5) * limits[2]]
        theta, q = plant.eta[3], plant.nu[3]
        tau[1] += -40.0 * theta - 20.0 * q
        if k % 50 == 0:
            tau[1] = rng.choice((-1.5, 1.5)) * limits[1]
        plant.step(*tau)
        applied = plant.applied
        log.append(tuple(x.hex() for x in (*plant.eta, *plant.nu, *applied.tau))
                   + tuple(map(repr, applied.saturated)))
    return log


@pytest.mark.parametrize(('lag', 'delay'), [(0.0, 0), (0.08, 2)])
def test_compiled_and_interpreted_plants_fly_the_same_bits(restore_backend, lag: float,
                                                           delay: int) -> None:
    pytest.importorskip('numba')
    interpreted = _fly('interpreted', lag, delay)
    assert plant_module._advance is kernels.python_function(plant_module._advance)
    compiled = _fly('compiled', lag, delay)
    assert plant_module._advance is not kernels.python_function(plant_module._advance)
    assert any('True' in row for row in compiled)  # the clipping was exercised
    assert compiled == interpreted


def test_compiled_and_interpreted_disturbances_give_the_same_bits(restore_backend) -> None:
    pytest.importorskip('numba')
    rng = random.Random(4)
    # Up to three terms a channel, some channels without any.
    components = {name: tuple(Sinusoid(rng.uniform(-3.0, 3.0), rng.uniform(0.01, 3.0),
                                       rng.uniform(-3.2, 3.2))
                              for _ in range(rng.randrange(4)))
                  for name in CHANNELS}
    times = [rng.uniform(0.0, 2000.0) for _ in range(3000)] + [0.0, 1e-300, 1e9]
    values = {}
    for backend in ('interpreted', 'compiled'):
        kernels.use(backend)
        disturbance = CompositeDisturbance(components, onset=0.0)
        values[backend] = [tuple(x.hex() for x in disturbance.value(t)) for t in times]
    kernel = disturbance_module._sum_of_sines
    assert kernel is not kernels.python_function(kernel)
    assert values['compiled'] == values['interpreted']
