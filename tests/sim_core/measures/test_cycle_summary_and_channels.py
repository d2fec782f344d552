"""The test-bed formulas in closed form: brake torque, bmep, power and bsfc of a cycle summary, and the DAQ
channels' unit conversions, on hand-made block records with round numbers."""
import math
from types import SimpleNamespace as NS

import numpy as np
import pytest

from sim_core.measures.cycle_summary import summarize_cycle
from sim_core.measures.daq_channels import CRANK_NAMES, TIME_NAMES, TIME_UNITS, crank_channels, time_channels

RPM = 1500.0
W = RPM * math.pi / 30.0          # 157.08 rad/s
VD = math.pi / 4 * 0.14 ** 2 * 0.18   # per cylinder, Table 1 bore and stroke: 2.771 L
K = 10


def _cycle(gas_nm=300.0, friction_nm=50.0, fuel_mg=196.2, work_j=5000.0):
    """One engine cycle (720 deg) in blocks of K deg at constant speed: every cylinder gives gas_nm of gas
    torque and friction_nm of friction at every degree, injects fuel_mg once, does work_j of p dV work."""
    dt = 4 * math.pi / W / 720
    blocks = []
    for k in range(720 // K):
        t = (k * K + 1 + np.arange(K)) * dt
        shaft = NS(speed_rad_s=np.full(K, W), load_torque_nm=np.full(K, 1500.0), time_s=t,
                   load_coefficient_nm_s2=np.full(K, 1500.0 / W ** 2), brake_lever=np.full(K, 0.6))
        air = NS(intake_p_pa=np.full(K, 1.4e5), exhaust_p_pa=np.full(K, 1.3e5), tc_speed_rad_s=np.full(K, 3000.0),
                 compressor_pressure_ratio=np.full(K, 1.45))
        pump = NS(rack_mm=np.full(K, 9.5))
        cyls = []
        for i in range(6):
            fuel = np.zeros(K)
            if k == 5 + 6 * i:
                fuel[0] = fuel_mg * 1e-6
            cyls.append(NS(work_j=np.full(K, work_j / 720), fuel_injected_kg=fuel,
                           main_p_pa=np.full(K, 60e5 + i * 1e5) if k == 20 else np.full(K, 2e5),
                           pre_p_pa=np.full(K, 58e5 + i * 1e5) if k == 20 else np.full(K, 2e5),
                           gas_torque_nm=np.full(K, gas_nm), inertia_torque_nm=np.zeros(K),
                           friction_torque_nm=np.full(K, friction_nm)))
        blocks.append(NS(shaft=shaft, air=air, pump=pump, cylinders=cyls))
    return blocks


@pytest.mark.validation
def test_torque_bmep_power_and_bsfc_in_closed_form():
    """T = 6 (300 - 50) = 1500 N m at 1500 rpm: P = T w = 235.6 kW; bmep = 4 pi T / V_tot = 11.34 bar;
    fuel 6 x 196.2 mg per cycle of 0.08 s = 52.97 kg/h, bsfc = 52 974 g/h / 235.6 kW = 224.8 g/kWh."""
    s = summarize_cycle(_cycle(), 0.0, VD, full_load_fraction=lambda kl, w: kl * w * w / 1520.0)
    torque = 6 * (300.0 - 50.0)
    assert s["torque_nm"] == pytest.approx(torque, rel=1e-12)
    assert s["duration_s"] == pytest.approx(0.08, rel=1e-12)            # 720 deg at 1500 rpm
    power_w = torque * W
    assert s["power_kw"] == pytest.approx(power_w / 1e3, rel=1e-12)
    assert s["power_kw"] == pytest.approx(235.62, abs=0.01)
    assert s["bmep_bar"] == pytest.approx(4 * math.pi * torque / (6 * VD) / 1e5, rel=1e-12)
    assert s["bmep_bar"] == pytest.approx(11.34, abs=0.01)
    assert s["fmep_bar"] == pytest.approx(4 * math.pi * 6 * 50.0 / (6 * VD) / 1e5, rel=1e-12)
    fuel_g_per_h = 6 * 196.2e-3 / 0.08 * 3600
    assert s["bsfc_g_per_kwh"] == pytest.approx(fuel_g_per_h / (power_w / 1e3), rel=1e-12)
    assert s["bsfc_g_per_kwh"] == pytest.approx(224.83, abs=0.01)
    assert s["imep_bar"] == pytest.approx(6 * 5000.0 / (6 * VD) / 1e5, rel=1e-12)
    assert s["imep_bar_3"] == pytest.approx(5000.0 / VD / 1e5, rel=1e-12)
    assert s["speed_rpm"] == pytest.approx(1500.0, rel=1e-12)
    assert s["fuel_mg_per_cyl"] == pytest.approx(196.2, rel=1e-12) and s["fuel_mg_4"] == pytest.approx(196.2)
    assert s["boost_bar"] == pytest.approx(1.4) and s["exhaust_bar"] == pytest.approx(1.3)
    assert s["tc_speed_rpm"] == pytest.approx(3000.0 * 30 / math.pi)
    assert s["pmax_main_bar"] == pytest.approx(65.0) and s["pmax_pre_bar_1"] == pytest.approx(58.0)
    assert s["load_pct"] == pytest.approx(100 * 1500.0 / 1520.0)


def test_no_brake_work_gives_no_bsfc():
    s = summarize_cycle(_cycle(gas_nm=50.0, friction_nm=50.0), 0.0, VD)
    assert s["torque_nm"] == pytest.approx(0.0, abs=1e-9) and math.isnan(s["bsfc_g_per_kwh"])
    assert math.isnan(s["load_pct"])


def test_daq_channels_units():
    """Pressures Pa -> bar, speeds rad/s -> rpm, fuel per degree -> kg/h over the degree's duration."""
    b = _cycle()[5]                      # the block where each cylinder's first injection is
    b.shaft.crank_angle_deg = np.arange(50.0, 60.0)
    b.air.intake_t_k = np.full(K, 320.0)
    b.air.exhaust_t_k = np.full(K, 800.0)
    b.air.compressor_outlet_t_k = np.full(K, 400.0)
    b.air.compressor_mass_flow_kg_s = np.full(K, 0.3)
    crank = crank_channels(b.shaft, b.cylinders, b.air)
    assert crank.names == CRANK_NAMES and set(crank.units) == {"bar"}
    assert np.array_equal(crank.axis, b.shaft.crank_angle_deg)
    assert crank.values[0] == pytest.approx(2.0) and crank.values.shape == (24, K)
    v = dict(zip(CRANK_NAMES, crank.values))
    for i in range(1, 7):      # every cylinder's ports carry its manifolds' pressure (no runners)
        assert v[f"cyl{i}_intake_p"] == pytest.approx(1.4) and v[f"cyl{i}_exhaust_p"] == pytest.approx(1.3)
    prev = b.shaft.time_s[0] - (b.shaft.time_s[1] - b.shaft.time_s[0])
    ch = time_channels(b.shaft, b.pump, b.air, b.cylinders, prev)
    assert ch.names == TIME_NAMES and len(ch.units) == len(TIME_NAMES) == ch.values.shape[0]
    v = dict(zip(TIME_NAMES, ch.values))
    u = dict(zip(TIME_NAMES, TIME_UNITS))
    assert u["speed_rpm"] == "rpm" and v["speed_rpm"] == pytest.approx(1500.0)
    assert u["boost_bar"] == "bar" and v["boost_bar"] == pytest.approx(1.4)
    assert v["exhaust_manifold_bar"] == pytest.approx(1.3)
    assert v["tc_speed_rpm"] == pytest.approx(3000.0 * 30 / math.pi)
    assert v["brake_torque_nm"] == pytest.approx(1500.0) and v["rack_mm"] == pytest.approx(9.5)
    dt = 4 * math.pi / W / 720
    fuel_first_degree = 196.2e-6 * 1                            # only cylinder 1 injects in block 5
    assert u["fuel_flow_kg_h"] == "kg/h"
    assert v["fuel_flow_kg_h"][0] == pytest.approx(fuel_first_degree / dt * 3600, rel=1e-9)
    assert v["fuel_flow_kg_h"][1:] == pytest.approx(0.0)
    assert v["air_flow_kg_s"] == pytest.approx(0.3) and v["intake_manifold_t_k"] == pytest.approx(320.0)
