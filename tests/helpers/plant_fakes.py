"""Tiny stand-in components with the block contract of docs/components.md, to test the plant's schedule.

Each fake logs the block index and the inputs it was given, and its outputs encode its block index, so a
test can check that block k was computed from the partners' block k-1 outputs. Flows conserve mass exactly
(up to rounding) so the plant's closure bookkeeping can be checked too.
"""
from __future__ import annotations

import numpy as np

from sim_core.records import (
    AirPathOutput,
    CylinderOutput,
    InjectionCommand,
    PumpOutput,
    ShaftOutput,
    cylinder_offset_deg,
)

Y_AIR = np.array([0.233, 0.767, 0.0, 0.0])


class FakeCylinder:
    def __init__(self, number: int):
        self.number = number
        self.offset = cylinder_offset_deg(number)
        self.m = np.array([0.001, 0.003, 0.0, 0.0])
        self.fuel_liquid = 0.0
        self.log = []          # (block index, speed, intake p, exhaust p, commands)
        self.pending = []

    def _phi(self, theta):
        return np.mod(theta - self.offset, 720.0)

    def _cycle(self, theta):
        return np.floor((theta - self.offset) / 720.0).astype(np.int64)

    def initial_output(self):
        o = CylinderOutput.zeros(1, cylinder=self.number)
        o.crank_angle_deg[:] = self._phi(np.array([0.0]))
        o.cycle = self._cycle(np.array([0.0]))
        o.main_mass_kg[:] = self.m
        o.main_p_pa[:] = 1e5
        return o

    def advance(self, window, speed_rad_s, intake, exhaust, commands):
        self.log.append((window.index, speed_rad_s, intake[0], exhaust[0], list(commands)))
        self.pending.extend(commands)
        K = window.n_deg
        theta = window.sample_deg
        o = CylinderOutput.zeros(K, cylinder=self.number)
        o.crank_angle_deg[:] = self._phi(theta)
        o.cycle = self._cycle(theta)
        for j in range(K):
            phi = o.crank_angle_deg[j]
            dm_in = 1e-7 * intake[0] / 1e5 * Y_AIR
            dm_out = 1e-3 * self.m
            self.m = self.m + dm_in - dm_out
            o.intake_mass_kg[j] = dm_in
            o.exhaust_mass_kg[j] = dm_out
            for cmd in list(self.pending):
                if abs(phi - 154.0) < 0.5:
                    o.fuel_injected_kg[j] += cmd.mass_kg
                    self.fuel_liquid += cmd.mass_kg
                    self.pending.remove(cmd)
            o.main_mass_kg[j] = self.m
            o.main_fuel_liquid_kg[j] = self.fuel_liquid
            o.main_p_pa[j] = 1e5 + 1e3 * window.index
            o.pre_p_pa[j] = 1e5
            o.gas_torque_nm[j] = speed_rad_s            # encodes the speed it was given
            o.friction_torque_nm[j] = 1.0
            o.work_j[j] = 1.0
        return o


class FakePump:
    def __init__(self, fuel_kg=1e-4):
        self.fuel = fuel_kg
        self.log = []
        self.rack = 10.0

    def initial_output(self):
        return PumpOutput(np.array([self.rack]), np.zeros(1), [])

    def advance(self, window, speed_rad_s):
        self.log.append((window.index, np.array(speed_rad_s)))
        K = window.n_deg
        nxt = np.arange(window.start_deg + K + 1, window.start_deg + 2 * K + 1)
        cmds = []
        for cyl in range(1, 7):
            off = cylinder_offset_deg(cyl)
            phi = np.mod(nxt - off, 720.0)
            hit = np.flatnonzero(phi == 154.0)
            if hit.size:
                cycle = int(np.floor((nxt[hit[0]] - off) / 720.0))
                cmds.append(InjectionCommand(cyl, cycle, 154.0, 10.0, self.fuel * (1 + 0.01 * cyl), 5e7,
                                             self.rack, float(speed_rad_s[-1]) * 30 / np.pi))
        return PumpOutput(np.full(K, self.rack), np.zeros(K), cmds)


class FakeDyno:
    def __init__(self, speed=120.0):
        self.speed = speed
        self.log = []
        self.t = 0.0

    def initial_output(self):
        o = ShaftOutput.zeros(1)
        o.speed_rad_s[:] = self.speed
        return o

    def advance(self, window, engine_torque, friction_torque):
        self.log.append((window.index, np.array(engine_torque), np.array(friction_torque)))
        K = window.n_deg
        o = ShaftOutput.zeros(K)
        o.crank_angle_deg[:] = window.sample_deg
        for j in range(K):
            self.t += np.pi / 180 / self.speed
            o.time_s[j] = self.t
        # speed encodes the block index so the partners' inputs can be traced
        o.speed_rad_s[:] = self.speed + 0.001 * (window.index + 1)
        o.engine_torque_nm[:] = engine_torque
        o.friction_torque_nm[:] = friction_torque
        return o


class FakeAirPath:
    def __init__(self):
        self.mi = 0.05 * Y_AIR
        self.me = 0.02 * Y_AIR
        self.air_in = 0.0
        self.exh_out = 0.0
        self.log = []

    def manifold_masses(self):
        return float(self.mi.sum()), float(self.me.sum())

    def _out(self, K, index):
        o = AirPathOutput.zeros(K)
        o.intake_p_pa[:] = 1.5e5 + index
        o.intake_t_k[:] = 320.0
        o.intake_y[:] = Y_AIR
        o.exhaust_p_pa[:] = 1.4e5
        o.exhaust_t_k[:] = 700.0
        o.exhaust_y[:] = Y_AIR
        o.air_in_kg[:] = self.air_in
        o.exhaust_out_kg[:] = self.exh_out
        return o

    def initial_output(self):
        return self._out(1, -1)

    def advance(self, window, cylinders, shaft=None):
        self.log.append((window.index, [int(c.cycle[-1]) for c in cylinders]))
        K = window.n_deg
        o = self._out(K, window.index)
        for j in range(K):
            for c in cylinders:
                if j >= len(c.intake_mass_kg):
                    continue
                self.mi = self.mi - c.intake_mass_kg[j]
                self.me = self.me + c.exhaust_mass_kg[j]
            a = 2e-6 * Y_AIR
            self.mi = self.mi + a
            self.air_in += a.sum()
            e = 1e-3 * self.me
            self.me = self.me - e
            self.exh_out += e.sum()
            o.air_in_kg[j] = self.air_in
            o.exhaust_out_kg[j] = self.exh_out
        return o


def fake_components():
    from sim_core.run.plant import PlantComponents
    return PlantComponents([FakeCylinder(i) for i in range(1, 7)], FakePump(), FakeDyno(), FakeAirPath())


class FixedBoundaryAirPath:
    """Infinite manifolds at fixed (p, T, Y): the cylinders' flows cross the boundary (for closure: the
    intake flows count as air in, the exhaust flows as exhaust out, one block late as in the real air path)."""

    def __init__(self, intake=(1.8e5, 320.0), exhaust=(1.7e5, 750.0), y=None):
        from sim_core.cylinder.cylinder import AIR_Y
        self.y = AIR_Y.copy() if y is None else np.asarray(y)
        self.intake, self.exhaust = intake, exhaust
        self.air_in = 0.0
        self.exh_out = 0.0

    def manifold_masses(self):
        return 0.0, 0.0

    def _out(self, K):
        o = AirPathOutput.zeros(K)
        o.intake_p_pa[:] = self.intake[0]
        o.intake_t_k[:] = self.intake[1]
        o.intake_y[:] = self.y
        o.exhaust_p_pa[:] = self.exhaust[0]
        o.exhaust_t_k[:] = self.exhaust[1]
        o.exhaust_y[:] = self.y
        o.air_in_kg[:] = self.air_in
        o.exhaust_out_kg[:] = self.exh_out
        return o

    def initial_output(self):
        return self._out(1)

    def advance(self, window, cylinders, shaft=None):
        K = window.n_deg
        o = self._out(K)
        for j in range(K):
            for c in cylinders:
                if j < len(c.intake_mass_kg):
                    self.air_in += c.intake_mass_kg[j].sum()
                    self.exh_out += c.exhaust_mass_kg[j].sum()
            o.air_in_kg[j] = self.air_in
            o.exhaust_out_kg[j] = self.exh_out
        return o
