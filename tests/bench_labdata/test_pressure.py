"""bench_labdata.pressure: the peak (the parabola through the largest sample and its neighbours, exact on a
parabola whether or not a sample beside the peak is missing) and the MFB angles of a heat release."""
import numpy as np
import pytest

from bench_labdata.pressure import TDC_DEG, mfb_angles, peak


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


def _wiebe(phi):
    """A cumulative heat release [J] rising from 170 to 240 degCA (Wiebe a = 5, m = 2), 4 kJ."""
    x = np.clip((phi - 170.0) / 70.0, 0.0, None)
    return 4000.0 * (1.0 - np.exp(-5.0 * x ** 3))


def _exact_angle(fraction):
    """Where the Wiebe curve reaches ``fraction`` of its 4 kJ (degCA, not aTDC)."""
    return 170.0 + 70.0 * (-np.log(1.0 - fraction) / 5.0) ** (1.0 / 3.0)


def test_mfb_of_a_monotone_heat_release_is_its_crossing():
    phi = np.arange(60.0, 297.0)
    got = mfb_angles(phi, _wiebe(phi))
    for f in (0.1, 0.5, 0.9):   # linear between 1-degree samples of a smooth curve: within 0.05 degCA
        assert got[f"mfb{int(f * 100)}_deg"] == pytest.approx(_exact_angle(f) - TDC_DEG, abs=0.05)


def test_an_early_spike_is_not_the_start_of_combustion():
    """A noise spike in early compression reaching 15 % of the rise (the noise of V dp is largest there):
    MFB10 stays at the burn's, not at the spike (the first crossing would have been 100 degCA early)."""
    phi = np.arange(60.0, 297.0)
    q = _wiebe(phi)
    q[phi == 80.0] += 600.0
    clean = mfb_angles(phi, _wiebe(phi))
    got = mfb_angles(phi, q)
    assert abs(got["mfb10_deg"] - clean["mfb10_deg"]) < 1.0, (got, clean)
    assert abs(got["mfb90_deg"] - clean["mfb90_deg"]) < 1.0, (got, clean)
