"""Shared helpers of the air-path tests: parameters, a shaft record, a toy six-cylinder flow source."""
import math

import numpy as np
from component_params import section

from sim_core.airpath.turbocharger import AirPathParams
from sim_core.properties.thermo import FUEL_STOICH_KG_PER_KG, mix_h, mix_r
from sim_core.records import ShaftOutput

AP = section("turbocharger", AirPathParams)


class Clock:
    """ShaftOutput blocks at constant speed (what the dyno would publish)."""

    def __init__(self, rpm):
        self.w = rpm * math.pi / 30.0
        self.t = 0.0

    def initial(self):
        s = ShaftOutput.zeros(1)
        s.speed_rad_s[:] = self.w
        return s

    def block(self, K):
        s = ShaftOutput.zeros(K)
        s.time_s[:] = self.t + np.arange(1, K + 1) * (math.pi / 180.0) / self.w
        s.speed_rad_s[:] = self.w
        self.t = float(s.time_s[-1])
        return s


def toy_engine_flows(out, K, fuel_kg, t_exhaust_k, vol_eff=0.92, swept_m3=2.7709e-3):
    """Smooth (non-pulsating) engine flows per degree from the manifold state at the end of the last block:
    intake = vol_eff * rho_im * swept per cylinder per 720 deg, exhaust = that + fuel burned, at t_exhaust."""
    pim, tim, yi = out.intake_p_pa[-1], out.intake_t_k[-1], out.intake_y[-1]
    ma = vol_eff * pim / (mix_r(yi) * tim) * swept_m3 * 6 / 720.0
    dmi = np.tile(yi * ma, (K, 1))
    hi = np.full(K, ma * mix_h(tim, yi))
    ye = yi * ma + FUEL_STOICH_KG_PER_KG * fuel_kg * 6 / 720.0
    dme = np.tile(ye, (K, 1))
    he = np.full(K, mix_h(t_exhaust_k, ye / ye.sum()) * ye.sum())
    return dmi, hi, dme, he
