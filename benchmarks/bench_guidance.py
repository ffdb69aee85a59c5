"""
Cost of the guidance loop per step: trajectory sample, FFC-LOS with a feedforward profile.

Prints figures; asserts nothing. Run with ``.venv/bin/python benchmarks/bench_guidance.py``.
"""

from __future__ import annotations

import time

from larc_common.state import VehicleState
from larc_guidance.ffc_los import FfcLosGuidance, GuidanceGains
from larc_guidance.profile import FeedforwardProfile, ProfileMetadata
from larc_guidance.trajectory import NetCageSpiral
import numpy as np

STEPS = 60000


def main() -> None:
    """Print the figures (best of 5)."""
    trajectory = NetCageSpiral()
    times = np.arange(0.0, 600.0 + 1e-9, 0.01)
    profile = FeedforwardProfile(times, 0.01 * np.ones((times.size, 3)),
                                 ProfileMetadata(iteration=1,
                                                 trajectory_id=trajectory.trajectory_id))
    guidance = FfcLosGuidance(GuidanceGains(), trajectory.trajectory_id, profile)
    states = [VehicleState(t=k * 0.01, eta=(0.1, 0.2, 0.3, 0.01, 0.02),
                           nu=(1.3, 0.01, 0.0, 0.0, 0.1)) for k in range(STEPS)]
    samples = [trajectory.sample(s.t) for s in states]

    def best(run) -> float:  # type: ignore[no-untyped-def]
        result = float('inf')
        for _ in range(5):
            start = time.perf_counter()
            run()
            result = min(result, time.perf_counter() - start)
        return result / STEPS * 1e6

    sample_us = best(lambda: [trajectory.sample(s.t) for s in states])
    guidance_us = best(lambda: [guidance.step(s, r) for s, r in zip(states, samples,
                                                                     strict=True)])
    print(f'trajectory sample (seed route, analytic)   {sample_us:6.2f} us/step')
    print(f'FFC-LOS step with feedforward profile      {guidance_us:6.2f} us/step')
    print(f'600 s mission at 100 Hz: {(sample_us + guidance_us) * STEPS * 1e-6:.2f} s')


if __name__ == '__main__':
    main()
