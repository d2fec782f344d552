"""bench_labdata.pressure.peak: the parabola through the largest sample and its neighbours, exact on a parabola
whether or not a sample beside the peak is missing."""
import numpy as np
import pytest

from bench_labdata.pressure import peak


def _parabola(x):
    return 80.0 - 0.45 * (x - 5.37) ** 2


@pytest.mark.parametrize("phi", [np.arange(0.0, 12.0), np.array([0.0, 1, 2, 3, 4, 6, 7, 8]),
                                 np.array([0.0, 1, 2, 3, 4, 5, 7, 8]), np.array([1.0, 2.5, 4.1, 5.0, 7.2, 9.0])])
def test_peak_of_a_parabola_is_exact(phi):
    """Evenly spaced, the sample after or before the peak dropped, uneven."""
    pmax, at = peak(phi, _parabola(phi))
    assert pmax == pytest.approx(80.0, abs=1e-12) and at == pytest.approx(5.37, abs=1e-12)


def test_a_peak_at_the_edge_is_the_largest_sample():
    phi = np.arange(5.0)
    assert peak(phi, phi * 2.0) == (8.0, 4.0)
    assert peak(phi, -phi) == (0.0, 0.0)
