"""Instantaneous friction torque of one cylinder, Rezeka & Henein (SAE 840179) six-part form, MODEL.md 4.

With the piston speed U_p = ω ds/dα (geometry.piston_kinematics), a piston-axis friction force F gives the
crank torque T = |F| |ds/dα| (power balance T ω = |F U_p|).  p_g is the main-chamber gas pressure above the
crankcase pressure (≥ 0), α the crank angle from firing TDC.

1. ring viscous (hydrodynamic):    F = c_ring_viscous √(|U_p| (p_g + p_e))            (μ_oil lumped in c)
2. ring mixed (boundary, near TDC/BDC): F = c_ring_mixed (p_g + p_e)(1 − |sin α|)
3. piston skirt (hydrodynamic):    F = c_skirt |U_p|
4. valve train (flat follower, spring load): T = c_valve √(N_ref/N) (1 + g (L_in/L_in,max + L_ex/L_ex,max))
5. auxiliaries (pumps, fan, alternator): T = a0 + a1 N + a2 N²               (N in rpm)
6. journal bearings: Petroff T = c_bearing_petroff ω, plus load term T = c_bearing_load |F_piston|,
   F_piston = (p − p_cc) A_p − m_rec a_p the gas + reciprocating-inertia force on the crank train.

Constants are calibrated (config ``friction:``) to fmep ≈ 1.5–2.0 bar at rated with accessories 20–30 %
and piston group ≈ valve train + bearings.  The torque is positive (it opposes rotation).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

NONNEG = {"min": 0.0}


@dataclass(frozen=True)
class FrictionParams:
    """Rezeka–Henein constants per cylinder (``friction:`` section)."""

    ring_elastic_pressure_pa: float = field(metadata=NONNEG)
    c_ring_viscous: float = field(metadata=NONNEG)      # N / sqrt(m/s · Pa)
    c_ring_mixed: float = field(metadata=NONNEG)        # m² (force per unit pressure)
    c_skirt: float = field(metadata=NONNEG)             # N s/m
    c_valve: float = field(metadata=NONNEG)             # N m at N_ref
    valve_lift_gain: float = field(metadata=NONNEG)
    valve_ref_rpm: float = field(metadata={"gt": 0.0})
    aux_a0: float = field(metadata=NONNEG)              # N m
    aux_a1: float = field(metadata=NONNEG)              # N m / rpm
    aux_a2: float = field(metadata=NONNEG)              # N m / rpm²
    c_bearing_petroff: float = field(metadata=NONNEG)   # N m s
    c_bearing_load: float = field(metadata=NONNEG)      # m (friction coefficient × journal radius)
    crankcase_p_pa: float = field(default=1.0e5, metadata={"gt": 0.0})

    def as_array(self) -> np.ndarray:
        """Packed float64 parameters in the order friction_torque_parts expects."""
        return np.array([self.ring_elastic_pressure_pa, self.c_ring_viscous, self.c_ring_mixed, self.c_skirt,
                         self.c_valve, self.valve_lift_gain, self.valve_ref_rpm, self.aux_a0, self.aux_a1,
                         self.aux_a2, self.c_bearing_petroff, self.c_bearing_load, self.crankcase_p_pa])


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def friction_torque_parts(fp, phi_deg, omega, p_gas, ds, piston_force, lift_in_rel, lift_ex_rel, out):
    """Fill ``out[0:6]`` with the six torques [N m] (ring viscous, ring mixed, skirt, valve train,
    auxiliaries, bearings) and return their sum.  fp = FrictionParams.as_array(); ds = ds/dα [m/rad];
    piston_force the gas + inertia force along the cylinder axis [N]; lift_*_rel = L/L_max."""
    pe = fp[0]
    pg = p_gas - fp[12]
    if pg < 0.0:
        pg = 0.0
    up = abs(omega * ds)
    lever = abs(ds)
    a = (phi_deg - 180.0) * (math.pi / 180.0)
    n_rpm = omega * 30.0 / math.pi
    out[0] = fp[1] * math.sqrt(up * (pg + pe)) * lever
    out[1] = fp[2] * (pg + pe) * (1.0 - abs(math.sin(a))) * lever
    out[2] = fp[3] * up * lever
    out[3] = fp[4] * math.sqrt(fp[6] / max(n_rpm, 1.0)) * (1.0 + fp[5] * (lift_in_rel + lift_ex_rel))
    out[4] = fp[7] + fp[8] * n_rpm + fp[9] * n_rpm * n_rpm
    out[5] = fp[10] * omega + fp[11] * abs(piston_force)
    return out[0] + out[1] + out[2] + out[3] + out[4] + out[5]
