"""Typed block records exchanged between components (see docs/components.md).

Each record holds K samples at 1 °CA (the end of each degree of the block). The fields map one-to-one onto
the ROS block messages in ``msgs/bench_msgs``.
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np

SPECIES = ("O2", "N2", "CO2", "H2O")
N_SPECIES = len(SPECIES)
FIRING_ORDER = (1, 5, 3, 6, 2, 4)
N_CYLINDERS = 6


def cylinder_offset_deg(cylinder: int) -> int:
    """Engine angle at which ``cylinder`` (1-6) is at φ = 0 (BDC before compression)."""
    if cylinder not in FIRING_ORDER:
        raise ValueError(f"cylinder = {cylinder!r}: must be one of 1..6")
    return 120 * FIRING_ORDER.index(cylinder)


@dataclass(frozen=True)
class BlockWindow:
    """Block k covers engine degrees (start_deg, start_deg + n_deg]; samples at the end of each degree."""

    index: int
    start_deg: int
    n_deg: int

    @property
    def sample_deg(self) -> np.ndarray:
        return np.arange(self.start_deg + 1, self.start_deg + self.n_deg + 1, dtype=np.float64)


def _zeros(k: int, shape: tuple = ()) -> np.ndarray:
    return np.zeros((k,) + shape)


class _Record:
    """Helpers shared by all block records."""

    @classmethod
    def zeros(cls, k: int, **fixed):
        kwargs = {}
        for f in fields(cls):
            if f.name in fixed:
                kwargs[f.name] = fixed[f.name]
            elif f.type in ("np.ndarray",):
                shape = f.metadata.get("shape", ())
                kwargs[f.name] = _zeros(k, shape)
        return cls(**kwargs)

    def arrays(self) -> dict[str, np.ndarray]:
        return {f.name: getattr(self, f.name) for f in fields(self) if isinstance(getattr(self, f.name), np.ndarray)}


SP = {"shape": (N_SPECIES,)}


@dataclass
class ShaftOutput(_Record):
    """Brake + shaft state per degree (Eq. 5 integrated by the dyno)."""

    crank_angle_deg: np.ndarray
    time_s: np.ndarray
    speed_rad_s: np.ndarray
    engine_torque_nm: np.ndarray
    friction_torque_nm: np.ndarray
    load_torque_nm: np.ndarray
    brake_lever: np.ndarray
    load_coefficient_nm_s2: np.ndarray
    brake_fill: np.ndarray = None           # water fill of the brake casing, 0-1 (end of each degree)
    measured_torque_nm: np.ndarray = None   # trunnion load-cell reading of the absorbed torque (low-passed)


@dataclass
class AirPathOutput(_Record):
    """Compressor, aftercooler, manifolds, turbine and T/C shaft state per degree."""

    intake_p_pa: np.ndarray
    intake_t_k: np.ndarray
    intake_y: np.ndarray = field(metadata=SP)
    exhaust_p_pa: np.ndarray = None
    exhaust_t_k: np.ndarray = None
    exhaust_y: np.ndarray = field(default=None, metadata=SP)
    compressor_pressure_ratio: np.ndarray = None
    compressor_mass_flow_kg_s: np.ndarray = None
    compressor_efficiency: np.ndarray = None
    compressor_outlet_t_k: np.ndarray = None
    aftercooler_outlet_t_k: np.ndarray = None
    turbine_inlet_p_pa: np.ndarray = None
    turbine_mass_flow_kg_s: np.ndarray = None
    turbine_efficiency: np.ndarray = None
    tc_speed_rad_s: np.ndarray = None
    air_in_kg: np.ndarray = None
    exhaust_out_kg: np.ndarray = None


@dataclass
class CylinderOutput(_Record):
    """One cylinder (main chamber + prechamber) per degree: states, per-degree increments, torques."""

    cylinder: int
    crank_angle_deg: np.ndarray
    cycle: np.ndarray
    main_p_pa: np.ndarray
    main_t_k: np.ndarray
    main_v_m3: np.ndarray
    main_mass_kg: np.ndarray = field(metadata=SP)
    main_fuel_liquid_kg: np.ndarray = None
    main_fuel_prepared_kg: np.ndarray = None
    pre_p_pa: np.ndarray = None
    pre_t_k: np.ndarray = None
    pre_v_m3: np.ndarray = None
    pre_mass_kg: np.ndarray = field(default=None, metadata=SP)
    pre_fuel_liquid_kg: np.ndarray = None
    pre_fuel_prepared_kg: np.ndarray = None
    work_j: np.ndarray = None
    main_heat_j: np.ndarray = None
    pre_heat_j: np.ndarray = None
    main_heat_over_t_j_per_k: np.ndarray = None
    pre_heat_over_t_j_per_k: np.ndarray = None
    fuel_injected_kg: np.ndarray = None
    main_fuel_burned_kg: np.ndarray = None
    pre_fuel_burned_kg: np.ndarray = None
    intake_mass_kg: np.ndarray = field(default=None, metadata=SP)
    intake_enthalpy_j: np.ndarray = None
    intake_entropy_j_per_k: np.ndarray = None
    exhaust_mass_kg: np.ndarray = field(default=None, metadata=SP)
    exhaust_enthalpy_j: np.ndarray = None
    exhaust_entropy_j_per_k: np.ndarray = None
    throat_mass_kg: np.ndarray = field(default=None, metadata=SP)
    throat_enthalpy_j: np.ndarray = None
    throat_entropy_j_per_k: np.ndarray = None
    gas_torque_nm: np.ndarray = None
    inertia_torque_nm: np.ndarray = None
    friction_torque_nm: np.ndarray = None
    fuel_unburned_exhausted_kg: np.ndarray = None   # fuel unburned at EVO, leaving with the exhaust [kg]


@dataclass(frozen=True)
class InjectionCommand:
    """One injection (pump -> cylinder), per cylinder per cycle; rate shape from fuel_pump.injection_rate."""

    cylinder: int
    cycle: int
    start_deg: float
    duration_deg: float
    mass_kg: float
    mean_dp_pa: float
    rack_mm: float
    speed_rpm: float


@dataclass
class PumpOutput(_Record):
    """Rack (governor) state per degree and the injection commands issued in the block."""

    rack_mm: np.ndarray
    rack_velocity_mm_s: np.ndarray
    commands: list = field(default_factory=list)
