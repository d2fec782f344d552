"""Ideal-gas thermodynamic properties of the cylinder gas (O2, N2, CO2, H2O) and of the liquid fuel.

Physics (MODEL.md section 2): each species is an ideal gas whose properties follow the NASA 7-coefficient
polynomials of GRI-Mech 3.0 (identical to Cantera's ``gri30.yaml``), two ranges split at 1000 K:

    cp/R = a1 + a2 T + a3 T^2 + a4 T^3 + a5 T^4
    h/(R T) = a1 + a2 T/2 + a3 T^2/3 + a4 T^3/4 + a5 T^4/5 + a6/T
    s0/R = a1 ln T + a2 T + a3 T^2/2 + a4 T^3/3 + a5 T^4/4 + a7

Enthalpies are *absolute* (they include the enthalpy of formation), so the heat released by combustion
appears by itself in an energy balance written with absolute enthalpies: burning ``dm`` kg of fuel changes
the species masses by ``FUEL_STOICH_KG_PER_KG * dm`` and brings ``FUEL_H_J_PER_KG * dm`` of enthalpy.

Stable public API (imported by ``sim_core.cylinder.cylinder`` and ``sim_core.second_law.availability``; keep names stable)
-------------------------------------------------------------------------------------------------------
Constants
    SPECIES (from records), N_SPECIES, R_UNIVERSAL [J/(mol K)], P_REF_PA (1e5, the NASA reference pressure),
    T_REF_K (298.15), MW_KG_PER_MOL (4,), R_SPECIES_J_PER_KG_K (4,), MW_FUEL_KG_PER_MOL,
    LHV_J_PER_KG, FUEL_STOICH_KG_PER_KG (4,), FUEL_H_J_PER_KG, FUEL_S_J_PER_KG_K, FUEL_S_MOLAR_J_PER_MOL_K,
    NASA7_COEFFS (4, 2, 7) [species, (low, high), a1..a7], NASA7_T_MID_K.
Numba kernels (``@njit(cache=True, error_model="numpy", fastmath={"contract"})``, scalar, no allocation except where noted). ``w`` is a float64
composition vector of length 4 in SPECIES order: either mass fractions (the result is per kg) or species
masses in kg (the result is the extensive total), because every property except entropy is linear in w;
``mix_s`` normalises the mole fractions internally so it accepts both forms too.
    species_cp(i, T), species_h(i, T), species_u(i, T), species_s0(i, T)      -> J/kg/K, J/kg, J/kg, J/kg/K
    mix_r(w)              -> sum w_i R_i                                            [J/K per kg or total]
    mix_cp(T, w), mix_cv(T, w)                                                      [J/K per kg or total]
    mix_h(T, w), mix_u(T, w)                                                        [J per kg or total]
    mix_s(T, p, w)        -> sum w_i [s0_i(T) - R_i ln(x_i p / P_REF_PA)]           [J/K per kg or total]
    mix_u_cv(T, w)        -> (u, cv) in one pass (used by the cylinder kernel)
    temperature_from_u(u, w, t_guess) -> T with mix_u(T, w) = u (Newton on cv)
    temperature_from_h(h, w, t_guess) -> T with mix_h(T, w) = h (Newton on cp; compressor, turbine)
    viscosity(T)          -> 3.3e-7 T^0.7 Pa s (MODEL.md 2)
    conductivity(T, cp_mass) -> mu cp / 0.7 W/(m K)
Python helpers (vectorised over T, for tests and post-processing):
    species_cp_array(T), species_h_array(T), species_s0_array(T)  -> arrays (..., 4)
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from sim_core.records import N_SPECIES, SPECIES

R_UNIVERSAL = 8.314462618  # J/(mol K), CODATA 2018, the value Cantera uses
P_REF_PA = 1.0e5           # NASA polynomial reference pressure (= the paper's dead-state p0 = 1 bar)
T_REF_K = 298.15

# Molar masses from the element weights used by Cantera (O 15.999, N 14.007, C 12.011, H 1.008 g/mol).
_W_O, _W_N, _W_C, _W_H = 15.999e-3, 14.007e-3, 12.011e-3, 1.008e-3
MW_KG_PER_MOL = np.array([2 * _W_O, 2 * _W_N, _W_C + 2 * _W_O, 2 * _W_H + _W_O])
R_SPECIES_J_PER_KG_K = R_UNIVERSAL / MW_KG_PER_MOL
MW_FUEL_KG_PER_MOL = 12 * _W_C + 26 * _W_H  # n-dodecane C12H26

NASA7_T_MID_K = 1000.0
# GRI-Mech 3.0 NASA-7 coefficients [species][0 = 200/300-1000 K, 1 = 1000-3500/5000 K][a1..a7].
NASA7_COEFFS = np.array([
    [[3.78245636, -2.99673416e-03, 9.84730201e-06, -9.68129509e-09, 3.24372837e-12, -1063.94356, 3.65767573],
     [3.28253784, 1.48308754e-03, -7.57966669e-07, 2.09470555e-10, -2.16717794e-14, -1088.45772, 5.45323129]],
    [[3.298677, 1.4082404e-03, -3.963222e-06, 5.641515e-09, -2.444854e-12, -1020.8999, 3.950372],
     [2.92664, 1.4879768e-03, -5.68476e-07, 1.0097038e-10, -6.753351e-15, -922.7977, 5.980528]],
    [[2.35677352, 8.98459677e-03, -7.12356269e-06, 2.45919022e-09, -1.43699548e-13, -48371.9697, 9.90105222],
     [3.85746029, 4.41437026e-03, -2.21481404e-06, 5.23490188e-10, -4.72084164e-14, -48759.166, 2.27163806]],
    [[4.19864056, -2.0364341e-03, 6.52040211e-06, -5.48797062e-09, 1.77197817e-12, -30293.7267, -0.849032208],
     [3.03399249, 2.17691804e-03, -1.64072518e-07, -9.7041987e-11, 1.68200992e-14, -30004.2971, 4.9667701]],
])
assert NASA7_COEFFS.shape == (N_SPECIES, 2, 7) and SPECIES == ("O2", "N2", "CO2", "H2O")

# ---------------------------------------------------------------------------------------------- fuel
LHV_J_PER_KG = 42.5e6  # paper: dodecane, LHV = 42 500 kJ/kg (products H2O vapour, 298.15 K)
# C12H26 + 18.5 O2 -> 12 CO2 + 13 H2O, per kg of fuel burned (sum = 1 to rounding).
FUEL_STOICH_KG_PER_KG = np.array([
    -18.5 * MW_KG_PER_MOL[0], 0.0, 12.0 * MW_KG_PER_MOL[2], 13.0 * MW_KG_PER_MOL[3]]) / MW_FUEL_KG_PER_MOL
# close the mass balance to the last bit: the H2O entry takes up the rounding so the entries sum to 1.0
FUEL_STOICH_KG_PER_KG[3] = 1.0 - (FUEL_STOICH_KG_PER_KG[0] + FUEL_STOICH_KG_PER_KG[2])
# Liquid-fuel standard molar entropy at 298.15 K: n-dodecane liquid S° = 490.66 J/(mol K), NIST Chemistry
# WebBook, n-dodecane condensed-phase thermochemistry data (S°liquid at 298.15 K; Finke et al., 1954).
# Treated as temperature-independent (the fuel is injected near 298-350 K; sensible terms are neglected
# exactly as its enthalpy is taken constant below).
FUEL_S_MOLAR_J_PER_MOL_K = 490.66
FUEL_S_J_PER_KG_K = FUEL_S_MOLAR_J_PER_MOL_K / MW_FUEL_KG_PER_MOL


def _h_species_py(i: int, t: float) -> float:
    a = NASA7_COEFFS[i, 0 if t < NASA7_T_MID_K else 1]
    return R_SPECIES_J_PER_KG_K[i] * t * (a[0] + a[1] * t / 2 + a[2] * t**2 / 3 + a[3] * t**3 / 4
                                           + a[4] * t**4 / 5 + a[5] / t)


# Absolute enthalpy of the liquid fuel (constant, evaluated at 298.15 K) set so that burning 1 kg at
# 298.15 K to CO2 + H2O(vapour) releases exactly LHV:  LHV = h_f - sum_i nu_i h_i(298.15)  (nu_O2 < 0).
FUEL_H_J_PER_KG = LHV_J_PER_KG + sum(FUEL_STOICH_KG_PER_KG[i] * _h_species_py(i, T_REF_K) for i in range(4))

# private module-level copies captured as compile-time constants by numba
_C = NASA7_COEFFS.copy()
_R = R_SPECIES_J_PER_KG_K.copy()
_MW = MW_KG_PER_MOL.copy()
_TMID = NASA7_T_MID_K
_PREF = P_REF_PA


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def species_cp(i, t):
    """cp of species i [J/(kg K)] at T [K] (NASA-7, GRI-Mech 3.0)."""
    r = 0 if t < _TMID else 1
    return _R[i] * (_C[i, r, 0] + t * (_C[i, r, 1] + t * (_C[i, r, 2] + t * (_C[i, r, 3] + t * _C[i, r, 4]))))


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def species_h(i, t):
    """Absolute (formation-inclusive) enthalpy of species i [J/kg] at T [K] (NASA-7)."""
    r = 0 if t < _TMID else 1
    return _R[i] * (t * (_C[i, r, 0] + t * (_C[i, r, 1] / 2 + t * (_C[i, r, 2] / 3 + t * (
        _C[i, r, 3] / 4 + t * _C[i, r, 4] / 5)))) + _C[i, r, 5])


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def species_u(i, t):
    """Absolute internal energy u = h - R T of species i [J/kg]."""
    return species_h(i, t) - _R[i] * t


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def species_s0(i, t):
    """Standard-state (1 bar) entropy of species i [J/(kg K)] at T [K] (NASA-7)."""
    r = 0 if t < _TMID else 1
    return _R[i] * (_C[i, r, 0] * math.log(t) + t * (_C[i, r, 1] + t * (_C[i, r, 2] / 2 + t * (
        _C[i, r, 3] / 3 + t * _C[i, r, 4] / 4))) + _C[i, r, 6])


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def mix_r(w):
    """Gas constant sum w_i R_i: J/(kg K) for mass fractions, J/K (= pV/T) for species masses."""
    s = 0.0
    for i in range(4):
        s += w[i] * _R[i]
    return s


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def mix_cp(t, w):
    """Mixture cp = sum w_i cp_i(T)."""
    s = 0.0
    for i in range(4):
        s += w[i] * species_cp(i, t)
    return s


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def mix_cv(t, w):
    """Mixture cv = sum w_i (cp_i(T) - R_i)."""
    s = 0.0
    for i in range(4):
        s += w[i] * (species_cp(i, t) - _R[i])
    return s


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def mix_h(t, w):
    """Mixture absolute enthalpy sum w_i h_i(T)."""
    s = 0.0
    for i in range(4):
        s += w[i] * species_h(i, t)
    return s


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def mix_u(t, w):
    """Mixture absolute internal energy sum w_i (h_i(T) - R_i T)."""
    s = 0.0
    for i in range(4):
        s += w[i] * (species_h(i, t) - _R[i] * t)
    return s


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def mix_u_cv(t, w):
    """(u, cv) of the mixture in one pass; same conventions as mix_u and mix_cv."""
    u = 0.0
    cv = 0.0
    for i in range(4):
        u += w[i] * (species_h(i, t) - _R[i] * t)
        cv += w[i] * (species_cp(i, t) - _R[i])
    return u, cv


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def mix_s(t, p, w):
    """Mixture entropy sum w_i [s0_i(T) - R_i ln(x_i p / p_ref)] (Gibbs-Dalton ideal mixture, MODEL.md 2).

    x_i are mole fractions computed from w (so w may be fractions or masses); species with w_i = 0 add
    nothing.  p in Pa.
    """
    r = 0 if t < _TMID else 1
    lt = math.log(t)
    nt = 0.0
    for i in range(4):
        nt += w[i] / _MW[i]
    lpn = math.log(p / (_PREF * nt))
    s = 0.0
    for i in range(4):
        if w[i] > 0.0:
            s0 = _C[i, r, 0] * lt + t * (_C[i, r, 1] + t * (_C[i, r, 2] / 2 + t * (
                _C[i, r, 3] / 3 + t * _C[i, r, 4] / 4))) + _C[i, r, 6]
            s += w[i] * _R[i] * (s0 - math.log(w[i] / _MW[i]) - lpn)
    return s


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def temperature_from_u(u, w, t_guess):
    """Temperature [K] such that mix_u(T, w) = u, by Newton iteration on du/dT = cv (to 1e-10 K)."""
    t = t_guess
    for _ in range(50):
        uu, cv = mix_u_cv(t, w)
        dt = (u - uu) / cv
        t += dt
        if t < 50.0:
            t = 50.0
        if abs(dt) < 1e-10 * t:
            break
    return t


@njit(cache=True)
def temperature_from_h(h, w, t_guess):
    """Temperature [K] such that mix_h(T, w) = h, by Newton iteration on dh/dT = cp (to 1e-10 K relative)."""
    t = t_guess
    for _ in range(50):
        dt = (h - mix_h(t, w)) / mix_cp(t, w)
        t += dt
        if t < 50.0:
            t = 50.0
        if abs(dt) < 1e-10 * t:
            break
    return t


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def viscosity(t):
    """Dynamic viscosity of the gas, mu = 3.3e-7 T^0.7 Pa s (fit to air/burned gas, MODEL.md 2)."""
    return 3.3e-7 * t ** 0.7


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def conductivity(t, cp_mass):
    """Thermal conductivity k = mu cp / Pr with Pr = 0.7 [W/(m K)]; cp_mass in J/(kg K)."""
    return viscosity(t) * cp_mass / 0.7


def _per_species(fn, t) -> np.ndarray:
    t = np.asarray(t, dtype=np.float64)
    out = np.empty(t.shape + (N_SPECIES,))
    flat = t.reshape(-1)
    o = out.reshape(-1, N_SPECIES)
    for k, tk in enumerate(flat):
        for i in range(N_SPECIES):
            o[k, i] = fn(i, float(tk))
    return out


def species_cp_array(t) -> np.ndarray:
    """cp_i(T) [J/(kg K)] for an array of T, shape T.shape + (4,)."""
    return _per_species(species_cp, t)


def species_h_array(t) -> np.ndarray:
    """Absolute h_i(T) [J/kg] for an array of T, shape T.shape + (4,)."""
    return _per_species(species_h, t)


def species_s0_array(t) -> np.ndarray:
    """Standard-state s0_i(T) [J/(kg K)] for an array of T, shape T.shape + (4,)."""
    return _per_species(species_s0, t)
