"""Pump element of the in-line (Bosch PE-P) pump: cam-driven plunger, pump chamber, fill and spill ports.

* Plunger lift from the cam (cylinder crank angle φ, the pump cam turning at half engine speed), harmonic
  flanks [A]: h(φ) = H/2 (1 − cos(π (φ − φ_0)/Φ)) over the rise φ_0 … φ_0 + Φ, then the mirror-image fall,
  zero elsewhere; dh/dφ follows.
* Ports: n_p equal circular ports of diameter d_p at one height in the barrel (the fill and the spill port;
  assumed with a helix on each side, as larger PE-P elements have for balance, so the helix uncovers both).
  The plunger's top edge covers them from the lift h_pc (port closure, the geometric start of delivery: the
  top edge is straight, constant start) and the helix edge uncovers them again from h_sp = h_pc + s_eff(z):
  the rack z turns the plunger, setting the effective stroke s_eff = (z − z_0) · ds/dz (helix lead).  The
  open area is n_p circular segments: A(h) = n_p [A_seg(h_pc − h) + A_seg(h − h_sp)] (each port's clipped
  to 0 … π d_p²/4), so a short (or negative, z < z_0) effective stroke never closes the ports completely.
  Flow to/from the gallery (constant feed pressure) is the orifice equation through C_d·A(h), taken at the
  step's end (``fuel_properties.reservoir_orifice_flow``).
* Chamber volume V_pc = V_0 − A_pl h + A_v y (y the delivery-valve lift: the valve moving off its seat
  enlarges the chamber below it); its fuel mass is the state, pressure from the equation of state.
"""
from __future__ import annotations

import math

from numba import njit


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def plunger_lift(phi_deg, phi0_deg, rise_deg, lift_m):
    """Plunger lift h [m] and velocity dh/dφ [m/°CA] at cylinder angle φ (harmonic rise then fall)."""
    x = (phi_deg - phi0_deg) / rise_deg
    if x <= 0.0 or x >= 2.0:
        return 0.0, 0.0
    w = math.pi / rise_deg          # x in (1, 2): the same expressions give the mirror-image fall
    return 0.5 * lift_m * (1.0 - math.cos(math.pi * x)), 0.5 * lift_m * w * math.sin(math.pi * x)


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def segment_area(u, d):
    """Area [m²] of a circle of diameter d uncovered to the height u from its edge (0 … π d²/4)."""
    if u <= 0.0:
        return 0.0
    if u >= d:
        return 0.25 * math.pi * d * d
    r = 0.5 * d
    c = r - u
    return r * r * math.acos(c / r) - c * math.sqrt(max(r * r - c * c, 0.0))


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def port_area(h, h_close, s_eff, d_port, n_ports):
    """Open area [m²] of ``n_ports`` equal ports at plunger lift h: uncovered below port closure and again
    after the helix spill."""
    a = segment_area(h_close - h, d_port) + segment_area(h - (h_close + s_eff), d_port)
    full = 0.25 * math.pi * d_port * d_port
    return n_ports * (a if a < full else full)


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def effective_stroke(rack_mm, zero_rack_mm, stroke_per_rack_mm):
    """Effective stroke s_eff [m] from the rack position (helix): (z − z_0) · ds/dz.  Negative below z_0:
    the helix edge then uncovers the port before the top edge has covered it (the port never closes)."""
    return (rack_mm - zero_rack_mm) * stroke_per_rack_mm * 1e-3


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def chamber_volume(v0, a_plunger, h, a_valve, y):
    """Pump-chamber volume V_0 − A_pl h + A_v y [m³]."""
    return v0 - a_plunger * h + a_valve * y
