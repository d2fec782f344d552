"""sim_core.cylinder.heat_transfer: Annand coefficient and surface heat rates."""
import pytest

from sim_core.cylinder.heat_transfer import annand_coefficient, annand_coefficient_reference, surface_heat_rate


@pytest.mark.parametrize("rho,t,cp,sp,d,a,b", [(20.0, 1800.0, 1300.0, 7.0, 0.14, 0.4, 0.7),
                                              (1.5, 350.0, 1010.0, 9.0, 0.0436, 0.6, 0.7),
                                              (60.0, 2600.0, 1400.0, 5.0, 0.14, 0.5, 0.8)])
def test_closed_form_equals_reference(rho, t, cp, sp, d, a, b):
    assert annand_coefficient(rho, t, cp, sp, d, a, b) == pytest.approx(
        annand_coefficient_reference(rho, t, cp, sp, d, a, b), rel=1e-12)


def test_coefficient_magnitude_and_trends():
    # typical diesel combustion conditions give O(1e3) W/m2K
    h = annand_coefficient(30.0, 1800.0, 1300.0, 8.0, 0.14, 0.4, 0.7)
    assert 500.0 < h < 5000.0
    assert annand_coefficient(60.0, 1800.0, 1300.0, 8.0, 0.14, 0.4, 0.7) > h     # denser gas
    assert annand_coefficient(30.0, 1800.0, 1300.0, 8.0, 0.0436, 0.4, 0.7) > h   # smaller chamber
    assert annand_coefficient(0.0, 1800.0, 1300.0, 8.0, 0.14, 0.4, 0.7) == 0.0


def test_surface_heat_rate():
    assert surface_heat_rate(1000.0, 0.0, 1500.0, 0.01, 500.0) == pytest.approx(1000.0 * 0.01 * 1000.0)
    assert surface_heat_rate(1000.0, 3.3e-8, 1500.0, 0.01, 500.0) == pytest.approx(
        0.01 * (1000.0 * 1000.0 + 3.3e-8 * (1500.0 ** 4 - 500.0 ** 4)))
    assert surface_heat_rate(1000.0, 3.3e-8, 400.0, 0.01, 500.0) < 0.0   # cold gas gains heat


def test_config_bounds_of_the_annand_section():
    """config/engine.yaml's heat_transfer section loads (b = 0.7), and the bounds are those documented in the
    dataclass: 0 < b <= 1, 250 K < liner_t_k <= 800 K; a value outside is refused naming the field."""
    from component_params import read_yaml_section

    from sim_core.config import ConfigError, from_dict
    from sim_core.cylinder.heat_transfer import HeatTransferParams
    base = read_yaml_section("heat_transfer")
    assert from_dict(HeatTransferParams, base, "heat_transfer").b == 0.7
    assert from_dict(HeatTransferParams, dict(base, b=1.0, liner_t_k=800.0), "heat_transfer").liner_t_k == 800.0
    for key, value in (("b", 1.01), ("b", 0.0), ("liner_t_k", 800.5), ("liner_t_k", 250.0)):
        with pytest.raises(ConfigError, match=rf"heat_transfer\.{key} = {value!r}"):
            from_dict(HeatTransferParams, dict(base, **{key: value}), "heat_transfer")
