import dataclasses
import math

import numpy as np
import pytest
from airpath_helpers import AP, Clock, toy_engine_flows

from sim_core.airpath.compressor import (
    CompressorMap,
    load_map_csv,
    parametric_efficiency,
    parametric_flow,
    parametric_map_rows,
    save_map_csv,
    table_flow,
)
from sim_core.airpath.turbocharger import AirPath
from sim_core.records import BlockWindow

C = AP.compressor
KAPPA = 0.4 / 1.4


def example_map():
    return load_map_csv("compressor_map_example.csv")


def test_map_csv_round_trip(tmp_path):
    rows = parametric_map_rows(C, [12000, 27000, 41000], n_points=6)
    m = CompressorMap.from_rows(rows)
    f = tmp_path / "map.csv"
    save_map_csv(m, f, comment="test map\nsecond comment line")
    back = load_map_csv(f)
    assert np.array_equal(back.rows(), m.rows())
    assert np.array_equal(np.sort(rows, axis=0), np.sort(back.rows(), axis=0))
    assert np.array_equal(back.speed_rpm, [12000, 27000, 41000])


def test_table_lookup_reproduces_the_table_at_its_points():
    m = example_map()
    tab = (m.speed_rpm, m.mass_flow_kg_s, m.pressure_ratio, m.efficiency, m.n_points)
    for s, flow, pr, eta in m.rows():
        mf, ef = table_flow(pr, s, KAPPA, *tab)
        assert mf == pytest.approx(flow, rel=1e-12) and ef == pytest.approx(eta, rel=1e-12)


def test_table_flow_monotone_in_pressure_ratio_and_speed():
    m = example_map()
    tab = (m.speed_rpm, m.mass_flow_kg_s, m.pressure_ratio, m.efficiency, m.n_points)
    for n in (5000.0, 15000.0, 35000.0, 48000.0, 60000.0):
        flows = [table_flow(pr, n, KAPPA, *tab)[0] for pr in np.linspace(0.9, 3.0, 300)]
        assert np.all(np.diff(flows) <= 1e-15)
    for pr in (1.05, 1.3, 1.6):
        flows = [table_flow(pr, n, KAPPA, *tab)[0] for n in np.linspace(10000, 50000, 200)]
        assert np.all(np.diff(flows) >= -1e-12)


def test_table_close_to_the_parametric_map_it_was_made_from():
    rho0 = 1e5 / (287.05 * 298.15)
    m = example_map()
    tab = (m.speed_rpm, m.mass_flow_kg_s, m.pressure_ratio, m.efficiency, m.n_points)
    n = 35000.0
    u = n * math.pi / 30 * C.impeller_diameter_m / 2
    for pr in (1.3, 1.5, 1.7):
        dh = 1004.5 * 298.15 * (pr ** KAPPA - 1)
        mp = parametric_flow(dh, u, rho0, C.impeller_diameter_m, C.head_coeff_zero_flow, C.flow_coeff_max)
        mt, _ = table_flow(pr, n, KAPPA, *tab)
        assert mt == pytest.approx(mp, rel=0.06)


def test_loader_rejects_bad_tables(tmp_path):
    f = tmp_path / "bad.csv"
    f.write_text("speed,flow,pr,eta\n1,2,3,4\n")
    with pytest.raises(ValueError, match="header"):
        load_map_csv(f)
    f.write_text("speed_rpm,mass_flow_kg_s,pressure_ratio,efficiency\n"
                 "1000,0.1,1.2,0.7\n1000,0.2,1.3,0.7\n2000,0.1,1.5,0.7\n2000,0.2,1.4,0.7\n")
    with pytest.raises(ValueError, match="falling pressure"):
        load_map_csv(f)


def test_parametric_speed_line_and_efficiency():
    rho0, d = 1.168, C.impeller_diameter_m
    u = 250.0
    flows = [parametric_flow(dh, u, rho0, d, C.head_coeff_zero_flow, C.flow_coeff_max)
             for dh in np.linspace(-2e4, 7e4, 200)]
    assert np.all(np.diff(flows) < 0) or flows[-1] == 0.0
    assert parametric_flow(C.head_coeff_zero_flow * u * u * 1.0001, u, rho0, d, C.head_coeff_zero_flow,
                           C.flow_coeff_max) == 0.0
    m_opt = C.flow_coeff_opt * rho0 * C.tip_speed_opt_m_s * d * d
    e = [parametric_efficiency(m, C.tip_speed_opt_m_s, rho0, d, C.eta_max, C.flow_coeff_opt,
                               C.tip_speed_opt_m_s, C.eta_flow_curvature, C.eta_speed_curvature, C.eta_min)
         for m in np.linspace(0.2, 2.0, 181) * m_opt]
    assert max(e) == pytest.approx(C.eta_max, rel=1e-12) and min(e) >= C.eta_min


def test_air_path_runs_on_the_table_map():
    p = dataclasses.replace(AP, compressor=dataclasses.replace(C, map_kind="table"))
    outs = []
    for params in (AP, p):
        ap = AirPath(params)
        clock = Clock(1500)
        shaft = clock.initial()
        out = ap.initial_output()
        for k in range(30 * 72):
            out = ap.advance_flows(BlockWindow(k, 10 * k, 10), shaft, *toy_engine_flows(out, 10, 205e-6, 840.0))
            shaft = clock.block(10)
        outs.append(out)
    assert outs[1].intake_p_pa[-1] == pytest.approx(outs[0].intake_p_pa[-1], rel=0.03)
    assert outs[1].tc_speed_rad_s[-1] == pytest.approx(outs[0].tc_speed_rad_s[-1], rel=0.05)
