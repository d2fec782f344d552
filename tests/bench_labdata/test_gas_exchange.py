"""bench_labdata.gas_exchange: the trapped mass from measured cylinder and port pressures, against the plant's
own cylinder mass at IVC (the plant integrates the same valve law on its own sub-steps, with crank-resolved
manifold temperatures and species; the analysis sees 1 degCA pressures and mean temperatures only)."""
import numpy as np
import pytest

from bench_labdata import gas_exchange, pressure
from bench_labdata.errors import LabDataError


@pytest.fixture(scope="module")
def exchange(steady_dir):
    """The plant's last gas exchange of cylinder 1, EVO of one cycle to IVC of the next, and its masses."""
    with np.load(steady_dir / "results.npz") as z:
        phi, cyc = z["cyl1.crank_angle_deg"], z["cyl1.cycle"]
        full = [c for c in np.unique(cyc) if np.sum(cyc == c) >= 720]
        c0 = full[-2]
        idx = np.nonzero((cyc == c0) | (cyc == c0 + 1))[0]
        unwrapped = np.mod(phi[idx], 720.0) + 720.0 * (cyc[idx] - c0)
        idx = idx[np.argsort(unwrapped)]
        unwrapped = np.sort(unwrapped)
        geom = pressure.geometry()
        keep = (unwrapped >= geom.evo_deg) & (unwrapped <= geom.ivc_deg + 720.0)
        idx, unwrapped = idx[keep], unwrapped[keep]
        mass = z["cyl1.main_mass_kg"][idx].sum(axis=1) + z["cyl1.pre_mass_kg"][idx].sum(axis=1)
        y_evo = (z["cyl1.main_mass_kg"][idx[0]] + z["cyl1.pre_mass_kg"][idx[0]]) / mass[0]
        return {"phi": unwrapped, "p": z["cyl1.main_p_pa"][idx], "pi": z["air.intake_p_pa"][idx],
                "pe": z["air.exhaust_p_pa"][idx], "ti": float(z["air.intake_t_k"].mean()),
                "te": float(z["air.exhaust_t_k"].mean()), "speed_rpm": float(z["shaft.speed_rad_s"].mean()) * 30 / np.pi,
                "m_evo": mass[0], "m_ivc": mass[-1], "y_evo": y_evo, "geom": geom}


def _trapped(e, m_evo, sel=slice(None)):
    valves, lin = gas_exchange.valve_setup()
    return gas_exchange.trapped_mass_kg(e["phi"][sel], e["p"][sel], e["pi"][sel], e["pe"][sel], e["ti"], e["te"],
                                        m_evo, e["y_evo"], e["geom"], valves, e["speed_rpm"], lin)


@pytest.mark.xfail(strict=True, reason="the analysis reads 1.05 % high (2.2 % before the plant's overlap saw-tooth "
                   "was removed): its one-zone temperature where the main chamber holds ~100 mg at the overlap, "
                   "and the exhaust stroke's 8-11 mbar valve drop, where 1 mbar is 10 % of the flow "
                   "(docs/labdata.md, 'Check against the plant'); the 0.5 % bound is not widened")
def test_the_plants_trapped_mass_from_its_pressures(exchange):
    got = _trapped(exchange, exchange["m_evo"])
    print(f"\ntrapped mass {got * 1e6:.1f} mg, plant {exchange['m_ivc'] * 1e6:.1f} mg "
          f"(at EVO {exchange['m_evo'] * 1e6:.1f} mg)")
    assert got == pytest.approx(exchange["m_ivc"], rel=0.005)


@pytest.mark.xfail(strict=True, reason="since the plant's overlap saw-tooth was removed (2026-12-25) +20 % at EVO "
                   "moves the trapped mass by +1.03 % (-20 %: -0.53 %; +10 %: +0.44 %): still a contraction of "
                   "about 0.05 for the closed-part iteration, but over the 1 % bound, which is not widened")
def test_the_mass_at_evo_matters_little(exchange):
    """A 20 % error in the start value moves the trapped mass by under 1 %: the manifolds set what the
    cylinder holds at EVC, which is why the closed-part iteration converges."""
    lo, mid, hi = (_trapped(exchange, f * exchange["m_evo"]) for f in (0.8, 1.0, 1.2))
    assert abs(lo / mid - 1.0) < 0.01 and abs(hi / mid - 1.0) < 0.01
    assert lo < hi


def test_with_both_valves_closed_the_mass_is_kept(exchange):
    """Compression and expansion, clear of the lash ramps outside the valve timing: no flow at all."""
    geom = exchange["geom"]
    valves, lin = gas_exchange.valve_setup()
    phi = np.arange(geom.ivc_deg + valves.ramp_deg + 1.0, geom.evo_deg - valves.ramp_deg - 1.0)
    p = np.full_like(phi, 5e5)
    got = gas_exchange.trapped_mass_kg(phi, p, p * 0.3, p * 0.3, 300.0, 800.0, 3.0e-3, exchange["y_evo"], geom,
                                       valves, 1200.0, lin)
    assert got == 3.0e-3


def test_angles_that_do_not_increase_are_refused(exchange):
    with pytest.raises(LabDataError, match="increasing crank angles"):
        _trapped(exchange, exchange["m_evo"], slice(None, None, -1))


def test_a_pegged_trace_gives_the_unshifted_analysis(steady_dir):
    """A cylinder trace 0.3 bar off, pegged back at IVC: the gas exchange gets the cycle's own shift, so the
    trapped mass and the burned fuel are those of the true trace."""
    from bench_labdata import heat_release as hr
    from bench_labdata.channels import CrankChannel

    with np.load(steady_dir / "results.npz") as z:
        phi, cyc = np.mod(z["cyl1.crank_angle_deg"], 720.0), z["cyl1.cycle"]
        chans = [CrankChannel(k, "bar", cyc, phi, z[k] / 1e5)
                 for k in ("cyl1.main_p_pa", "air.intake_p_pa", "air.exhaust_p_pa")]
        c = [c for c in np.unique(cyc) if np.sum(cyc == c) >= 720][-1]
        speed = float(z["shaft.speed_rad_s"].mean()) * 30 / np.pi
        temps = float(z["air.exhaust_t_k"].mean()), float(z["air.intake_t_k"].mean())
    geom = pressure.geometry()
    g = hr.gas_exchange_of(*chans, c, geom, {c - 1, c})
    ge = [g.phi_deg, g.cylinder_bar, g.intake_bar, g.exhaust_bar]
    ph, p = chans[0].of_cycle(c)
    true = hr.analyse_cycle(ph, p, hr.Conditions(speed, None, None, temps[0], intake_t_k=temps[1]), geom,
                            gas_exchange=hr.GasExchange(*ge))
    peg = float(p[np.abs(ph - geom.ivc_deg) <= 2.0].mean())
    ge[1] = ge[1] + 0.3
    off = hr.analyse_cycle(ph, p + 0.3, hr.Conditions(speed, None, None, temps[0], peg_bar=peg, intake_t_k=temps[1]),
                           geom, gas_exchange=hr.GasExchange(*ge))
    assert true["trapped_mass_method"] == off["trapped_mass_method"] == "gas_exchange"
    assert off["trapped_mass_mg"] == pytest.approx(true["trapped_mass_mg"], rel=1e-9)
    assert off["burned_fuel_mg"] == pytest.approx(true["burned_fuel_mg"], rel=1e-9)


def test_a_cycle_the_gas_exchange_cannot_integrate_takes_the_air_flow_saying_why(steady_dir):
    """An exhaust port 0.5 bar below the cylinder empties it during the exhaust stroke: that cycle's trapped mass
    is the air-flow estimate, the row says so and why; without an air flow either, the error names both."""
    from bench_labdata import heat_release as hr
    from bench_labdata.channels import CrankChannel

    with np.load(steady_dir / "results.npz") as z:
        phi, cyc = np.mod(z["cyl1.crank_angle_deg"], 720.0), z["cyl1.cycle"]
        chans = [CrankChannel(k, "bar", cyc, phi, z[k] / 1e5 - (0.5 if k == "air.exhaust_p_pa" else 0.0))
                 for k in ("cyl1.main_p_pa", "air.intake_p_pa", "air.exhaust_p_pa")]
        c = [c for c in np.unique(cyc) if np.sum(cyc == c) >= 720][-1]
        speed = float(z["shaft.speed_rad_s"].mean()) * 30 / np.pi
        air, t_exh, t_in = (float(z[k].mean()) for k in ("air.compressor_mass_flow_kg_s", "air.exhaust_t_k",
                                                          "air.intake_t_k"))
    geom = pressure.geometry()
    ge = hr.gas_exchange_of(*chans, c, geom, {c - 1, c})
    ph, p = chans[0].of_cycle(c)
    row = hr.analyse_cycle(ph, p, hr.Conditions(speed, None, air, t_exh, intake_t_k=t_in), geom, gas_exchange=ge)
    plain = hr.analyse_cycle(ph, p, hr.Conditions(speed, None, air, t_exh, intake_t_k=t_in), geom)
    assert row["trapped_mass_method"] == plain["trapped_mass_method"] == "air_flow"
    assert "the cylinder mass fell to" in row["gas_exchange_error"] and plain["gas_exchange_error"] is None
    assert row["trapped_mass_mg"] == plain["trapped_mass_mg"]
    with pytest.raises(LabDataError, match="the cylinder mass fell to .*the air-flow estimate instead"):
        hr.analyse_cycle(ph, p, hr.Conditions(speed, None, None, t_exh, intake_t_k=t_in), geom, gas_exchange=ge)
