"""Trapped mass at IVC by a gas-exchange analysis of measured pressures (a "three-pressure analysis").

From EVO of the cycle before to IVC the cylinder (main chamber + prechamber, one zone, volume V(φ)) exchanges
gas with the intake and exhaust manifolds through its valves. With the cylinder pressure p and the port
pressures p_i, p_e measured per degree, the mass balance

    dm/dt = ṁ_i(p_i, T_i → p) − ṁ_e(p, T → p_e),      T = p V / (m R)

is integrated over that interval (one step per sample interval, pressures at its midpoint). The flows are
the plant's isentropic restriction law through the valves' effective areas (sim_core.cylinder.flow and
.geometry, MODEL.md 3, with the engine config's ``valves`` and cam): inflow carries manifold gas at the
measured manifold temperature, outflow the cylinder's gas at its mean temperature, reverse flow likewise
(intake backflow re-enters as manifold gas). The start value is the closed part's mass at EVO; the result
depends on it only weakly (the manifolds set the mass the cylinder holds at EVC), so iterating it with the
closed-part analysis converges in a few passes.

Why: with a long overlap (this engine's valves overlap 98 °CA) the boost blows fresh air through the
cylinder, so air flow + a residual at the exhaust temperature overstates the trapped mass (by 25 % at the
nominal point), and the mean gas temperature, the Annand wall heat and the burned fuel follow it.
Assumptions: no blow-by, valve flow as the plant models it (on real data the discharge coefficients and
lift are themselves an assumption), the cylinder gas of the EVO composition throughout.
"""
from __future__ import annotations

import functools
import math

import numpy as np

from bench_labdata.errors import GasExchangeError, LabDataError


@functools.lru_cache(maxsize=8)
def valve_setup(engine_file=None):
    """(ValveParams, the flow law's linear fraction) of the engine config, read once per file (the analysis asks
    for it every cycle: 0.1 s a cycle to load the YAML again)."""
    from sim_core.cylinder.cylinder import CylinderParams
    from sim_core.config import CONFIG_DIR

    cp = CylinderParams.load(engine_file or CONFIG_DIR / "engine.yaml")
    return cp.valves, cp.settings.flow_linear_fraction


def _cd_table(valves, kind):
    from sim_core.cylinder.kernel_layout import CDN

    ld, cd = valves.cd_table(kind)
    a, b = np.zeros(CDN), np.zeros(CDN)
    a[:len(ld)], b[:len(cd)] = ld, cd
    return a, b, len(ld)


def _gamma(t_k, y):
    from sim_core.properties import thermo

    cp = thermo.mix_cp(t_k, y)
    return cp / (cp - thermo.mix_r(y))


def trapped_mass_kg(phi_deg, p_cyl_pa, p_intake_pa, p_exhaust_pa, t_intake_k: float, t_exhaust_k: float,
                    m_evo_kg: float, y_evo, geom, valves, speed_rpm: float, linear_fraction: float) -> float:
    """Cylinder mass at the last angle of ``phi_deg`` (increasing, unwrapped: EVO of the cycle before to IVC)
    from the mass ``m_evo_kg`` (composition ``y_evo``) at its first (module docstring)."""
    from sim_core.cylinder.cylinder import AIR_Y
    from sim_core.cylinder.flow import restriction_flow
    from sim_core.cylinder.geometry import cam_vector, valve_effective_area, valve_lift
    from sim_core.properties import thermo

    phi = np.asarray(phi_deg, dtype=float)
    if len(phi) < 2 or np.any(np.diff(phi) <= 0.0):
        raise LabDataError(f"gas-exchange analysis: needs increasing crank angles, got {len(phi)} samples")
    y_cyl, y_air = np.asarray(y_evo, dtype=float), np.asarray(AIR_Y, dtype=float)
    r_cyl, r_air = thermo.mix_r(y_cyl), thermo.mix_r(y_air)
    g_int, g_exh = _gamma(t_intake_k, y_air), _gamma(t_exhaust_k, y_cyl)
    cam = cam_vector(valves)
    ti, te = _cd_table(valves, "intake"), _cd_table(valves, "exhaust")
    s_per_deg = math.pi / 180.0 / (speed_rpm * math.pi / 30.0)
    m = float(m_evo_kg)
    for k in range(len(phi) - 1):
        a = 0.5 * (phi[k] + phi[k + 1])
        p = 0.5 * (p_cyl_pa[k] + p_cyl_pa[k + 1])
        pi, pe = 0.5 * (p_intake_pa[k] + p_intake_pa[k + 1]), 0.5 * (p_exhaust_pa[k] + p_exhaust_pa[k + 1])
        cyl_deg = a % 720.0
        t = p * (geom.main_volume(cyl_deg) + geom.prechamber_volume_m3) / (m * r_cyl)
        g = _gamma(t, y_cyl)
        a_i = valve_effective_area(valve_lift(cyl_deg, geom.ivo_deg, geom.ivc_deg, valves.intake_max_lift_m, cam),
                                   valves.intake_diameter_m, valves.intake_valve_count, *ti)
        a_e = valve_effective_area(valve_lift(cyl_deg, geom.evo_deg, geom.evc_deg, valves.exhaust_max_lift_m, cam),
                                   valves.exhaust_diameter_m, valves.exhaust_valve_count, *te)
        f_in = restriction_flow(a_i, pi, t_intake_k, r_air, g_int, p, t, r_cyl, g, linear_fraction)
        f_out = restriction_flow(a_e, p, t, r_cyl, g, pe, t_exhaust_k, r_cyl, g_exh, linear_fraction)
        m += (f_in - f_out) * (phi[k + 1] - phi[k]) * s_per_deg
        if not m > 0.0:
            raise GasExchangeError(f"gas-exchange analysis: the cylinder mass fell to {m * 1e6:.1f} mg at "
                                   f"{a:.1f} degCA (inconsistent port and cylinder pressures?)")
    return m
