"""The controllers' colours in Figures 4-7 tell the four thin lines apart, and from grey."""

from itertools import combinations
import math

from larc_bringup.report import COLORS, CONTROLLERS
from matplotlib.colors import to_rgb
import numpy as np

# Thin lines of similar lightness are told apart by hue (the CIELAB hue angle) and from the
# grey reference by chroma. ARC 'tab:orange' and PID 'darkgoldenrod', the colours before,
# were 22 degrees apart.
MIN_HUE_GAP_DEG = 45.0
MIN_CHROMA = 30.0


def cielab(color: str) -> np.ndarray:
    """Return the CIELAB coordinates (D65 white) of a matplotlib colour."""
    rgb = np.array(to_rgb(color))
    linear = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
    xyz = np.array([[0.4124, 0.3576, 0.1805],
                    [0.2126, 0.7152, 0.0722],
                    [0.0193, 0.1192, 0.9505]]) @ linear
    f = xyz / np.array([0.95047, 1.0, 1.08883])
    f = np.where(f > (6 / 29) ** 3, np.cbrt(f), f / (3 * (6 / 29) ** 2) + 4 / 29)
    return np.array([116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])])


def hue_gap_deg(a: str, b: str) -> float:
    """Return the smaller angle between two colours' CIELAB hues, in degrees."""
    hues = [math.degrees(math.atan2(lab[2], lab[1])) for lab in (cielab(a), cielab(b))]
    gap = abs(hues[0] - hues[1]) % 360.0
    return min(gap, 360.0 - gap)


def test_cielab_matches_known_values() -> None:
    np.testing.assert_allclose(cielab('white'), [100.0, 0.0, 0.0], atol=0.05)
    np.testing.assert_allclose(cielab('#ff0000'), [53.24, 80.09, 67.20], atol=0.1)


def test_every_controller_has_a_hue_of_its_own() -> None:
    assert set(COLORS) == set(CONTROLLERS)
    for name in CONTROLLERS:
        chroma = math.hypot(*cielab(COLORS[name])[1:])
        assert chroma >= MIN_CHROMA, f'{name} ({COLORS[name]}) is too grey: chroma {chroma:.0f}'
    for a, b in combinations(CONTROLLERS, 2):
        gap = hue_gap_deg(COLORS[a], COLORS[b])
        assert gap >= MIN_HUE_GAP_DEG, f'{a} and {b} hues are only {gap:.0f} deg apart'


def test_the_old_arc_and_pid_colours_fail_the_bound() -> None:
    assert hue_gap_deg('tab:orange', 'darkgoldenrod') < MIN_HUE_GAP_DEG
