"""Node ``dyno``: the hydraulic brake + shaft (sim_core.drivetrain.dyno), owner of /clock and of the bench commands.

Commands take effect at the start of the next block the dyno computes. A LoadRamp is installed there as
a sim_core LeverRamp from its ``start_time_s`` (or that block's start, if later); the lever then moves in
sim time inside sim_core.drivetrain.dyno, degree by degree. A goal that arrives before its start time therefore
gives the same run whenever it arrived, the same as ``bench run`` of the scenario (``ramp_command``).
Bad commands are refused with a message and change nothing: a LoadRamp goal that is invalid, or sent while the
bench is in ALARM or stopping, is rejected when it arrives (the reason in this node's log).

Limits (bench_nodes.limits, config/limits.yaml): after each block the dyno compares the engine speed (overspeed,
stall), the brake fill and lever, and the main- and prechamber pressures of the cylinder blocks it has just used
(pmax) with their levels. An alarm, its own or one on /diagnostics from another node, takes effect at the
block it names (``apply_at_block``): the state becomes ALARM (latched; ``message`` says which limit), a ramp is
cancelled and the lever held where it is (reactions ``hold`` and ``fuel_cut``; the fuel pump cuts the fuel),
and for ``stop`` the bench stops at the next block (STOPPED: every node finishes, the recorder closes the bag).
/bench/emergency_stop does that at once: ALARM, then STOPPED after the block in progress.

Wall-clock arrival never decides the block a ramp starts at when the launcher knows the ramp is coming
(``bench up`` with the scenario's ramp): parameter ``await_goals`` = 1 holds the dyno's start (its initial
state, hence the whole graph) until that many LoadRamp goals have been received and installed, so the goal's
``start_time_s`` is always still ahead and the ramp starts at the block of that sim time, however busy the
machine is. A goal that arrives after its start time (``bench ramp`` by hand) starts at the next block.

/clock and /bench/status are not block topics: /clock is published when ``clock_period_s`` of sim time
has passed since the last one (0 = every block), /bench/status at every ``status_period_deg`` crank degrees
and whenever the state or the target changes; both always at the first and the last block. Every /clock
and status message subscribed by the other nodes costs each of them a reception per message, so
publishing them every block at K = 10 cost about a third of the graph's CPU (docs/performance.md).
"""
from __future__ import annotations

import dataclasses
import math

from bench_msgs.action import LoadRamp
from bench_msgs.msg import BenchStatus, BrakeState, CylinderState, ShaftState
from bench_msgs.srv import Hold, Stop
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rosgraph_msgs.msg import Clock

from bench_nodes import limits, parameters
from bench_nodes.limit_monitor import ReactionListener
from bench_nodes.lockstep import publish_blocking
from bench_nodes.physics_node import PhysicsNode
from bench_wire import convert, topics
from bench_wire.codec import RecordCodec
from bench_wire.qos import STATUS_WRITER_QOS
from sim_core.records import CylinderOutput, ShaftOutput
from sim_core.run import schedule
from sim_core.run.scenarios import RampCommand
from sim_core.units import RPM_PER_RAD_S

TORQUE_FIELDS = ("gas_torque_nm", "inertia_torque_nm", "friction_torque_nm")
CYLINDER_FIELDS = TORQUE_FIELDS + ("main_p_pa", "pre_p_pa")   # the pressures for the pmax limits only
PA_PER_BAR = 1e5

MAX_LOAD_PCT = 110.0


def ramp_refusal(target_load_pct: float, duration_s: float, start_time_s: float = 0.0,
                 reference_speed_rpm: float = 0.0) -> str:
    """Why a LoadRamp goal is refused ('' when it is acceptable)."""
    if not math.isfinite(target_load_pct) or not 0.0 <= target_load_pct <= MAX_LOAD_PCT:
        return f"target_load_pct = {target_load_pct!r}: must be a number in 0..{MAX_LOAD_PCT:g} %"
    if not math.isfinite(duration_s) or duration_s <= 0.0:
        return f"duration_s = {duration_s!r}: must be a positive number of seconds"
    if not math.isfinite(start_time_s) or start_time_s < 0.0:
        return f"start_time_s = {start_time_s!r}: must be a sim time >= 0 s (0 = at the next block)"
    if not math.isfinite(reference_speed_rpm) or reference_speed_rpm < 0.0:
        return f"reference_speed_rpm = {reference_speed_rpm!r}: must be >= 0 rpm (0 = the current speed)"
    return ""


class DynoNode(PhysicsNode):
    """The dyno node: brake + shaft on the lock-step schedule, the bench commands, the bench state and the
    reactions to limit alarms (see the module doc)."""

    def __init__(self, **kwargs) -> None:
        super().__init__("dyno", **kwargs)
        self.scenario = parameters.declare(
            self, "scenario", str(self.snap.meta.get("scenario", "")), "name of the scenario of this run, reported in "
            "every /bench/status (default: the snapshot's); per run", read_only=True)
        self.dyno = self.snap.components.dyno
        self.codec = RecordCodec(ShaftOutput, ShaftState, BrakeState)
        self.cyl = RecordCodec(CylinderOutput, CylinderState)
        self.add_output(topics.SHAFT, ShaftState)
        self.add_output(topics.BRAKE, BrakeState)
        # keep-all like the block topics: with a history of 10, a recorder lagging more than 10 /clock messages
        # behind lost one, and two runs of the same config gave different bags (test_bag_determinism)
        self.clock_pub = self.add_output(topics.CLOCK, Clock)
        self.status_pub = self.add_output(topics.STATUS, BenchStatus, STATUS_WRITER_QOS)
        for topic in topics.CYLINDERS:
            self.add_input(topic, CylinderState)
        self._last_clock_s = -math.inf  # sim time of the last /clock message
        self.clock_period_s = parameters.declare(
            self, "clock_period_s", 0.005, "sim seconds between /clock messages (0 = every block); always at the "
            "first and the last block; a change applies from the next block", min_value=0.0, max_value=10.0,
            apply=self._set_clock_period)
        self.status_period_deg = parameters.declare(
            self, "status_period_deg", 720, "crank degrees between periodic /bench/status messages (0 = every "
            "block); also sent on every state or target change; a change applies from the next block",
            min_value=0, max_value=72000, apply=lambda v: setattr(self, "status_period_deg", int(v)))
        self._next_clock_s = -math.inf
        self._status_sent = None       # (state, target) of the last status published
        self.state = "RUNNING"
        # until a ramp sets one, the target is the load the brake is set to (the snapshot's last record may
        # predate k_L being set at the end of the warm-up: read the lever instead)
        w0 = float(self.snap.prev.shaft.speed_rad_s[-1])
        k0 = self.dyno.load_coefficient(self.dyno.lever_at(self.start_time_s))
        self.target_load_pct = 100.0 * float(self.dyno.load_fraction(k0, w0))
        self._pending_ramp = None      # (goal handle, RampCommand) to install at the next block
        self._active = None            # (goal handle, start time, end time, target %)
        self._ramp_complete = False
        self._ramp_errors: dict[int, str] = {}   # id(goal handle) -> why its ramp could not be installed
        self._last_shaft = self._ramp_end_shaft = self.snap.prev.shaft
        self.await_goals = parameters.declare(
            self, "await_goals", 0, "LoadRamp goals to receive before the dyno publishes its initial state (the "
            "launcher sets 1 when it sends the scenario's ramp, so the ramp's start block never depends on when "
            "the goal arrived); per run", read_only=True, min_value=0, max_value=100)
        self._goals_received = 0
        self.alarm_text = ""           # the limit alarm (or emergency stop) that put the bench in ALARM
        self._alarm_queue: list[tuple[int, str, str]] = []   # (apply at block, reaction, text), not yet applied
        self._stop_at_block: int | None = None               # a stop reaction: the block the bench stops at
        self._own_alarms = 0           # alarms of our own monitor already queued
        self._warnings: dict[str, str] = {}   # limit warnings shown in /bench/status: key -> text
        self._warning_queue: list[tuple[int, str, str]] = []  # (apply at block, key, text or '' = ended)
        ActionServer(self, LoadRamp, topics.LOAD_RAMP, execute_callback=self._execute_ramp,
                     goal_callback=self._on_goal,
                     cancel_callback=lambda handle: CancelResponse.ACCEPT)
        self.create_service(Hold, topics.HOLD, self._on_hold)
        self.create_service(Stop, topics.STOP, self._on_stop)
        self.create_service(Stop, topics.EMERGENCY_STOP, self._on_emergency_stop)
        self._alarms = ReactionListener(self, self._queue_alarm,
                                        lambda key, text, at: self._warning_queue.append((at, key, text)))
        self.warm_up(lambda c, prev, w: schedule.step_dyno(c.dyno, w, prev.cylinders))

    def ready_to_start(self) -> str:
        waits = super().ready_to_start()
        if waits or self._goals_received >= self.await_goals:
            return waits
        return f"{self.await_goals - self._goals_received} LoadRamp goal(s) (parameter await_goals)"

    # ---- messages -----------------------------------------------------------------------------------
    def _msgs(self, shaft, block_index: int, start_time_s: float) -> dict:
        load_pct = self.dyno.load_pct(shaft.load_coefficient_nm_s2, shaft.speed_rad_s)
        s_raw, b_raw = self.codec.encode(shaft, self.header(block_index, start_time_s), load_pct=load_pct)
        msgs = {topics.SHAFT: s_raw, topics.BRAKE: b_raw}
        t_end = float(shaft.time_s[-1])
        last = self.state == "STOPPED" or (self.stop_after_blocks and block_index >= self.stop_after_blocks)
        if block_index == 0 or last or t_end >= self._next_clock_s:
            msgs[topics.CLOCK] = Clock(clock=convert.time_msg(t_end))
            self._last_clock_s = t_end
            self._next_clock_s = t_end + self.clock_period_s
        end_deg = self.k0 * self.K + block_index * self.K
        on_period = self.status_period_deg == 0 or end_deg % self.status_period_deg < self.K
        if block_index == 0 or last or on_period or self._status_sent != self._status_key():
            msgs[topics.STATUS] = self._status(shaft, block_index)
        return msgs

    def _set_clock_period(self, value: float) -> None:
        self.clock_period_s = float(value)
        self._next_clock_s = self._last_clock_s + self.clock_period_s

    def _status_key(self) -> tuple:
        return self.state, self.target_load_pct, self.status_message

    @property
    def status_message(self) -> str:
        """BenchStatus.message: the alarm, else the limit warnings in force ('WARN ...'), else ''."""
        if self.alarm_text:
            return self.alarm_text
        return ("WARN " + "; ".join(self._warnings[k] for k in sorted(self._warnings))) if self._warnings else ""

    def _status(self, shaft, block_index: int) -> BenchStatus:
        w = float(shaft.speed_rad_s[-1])
        self._status_sent = self._status_key()
        return BenchStatus(stamp=convert.time_msg(float(shaft.time_s[-1])), state=self.state,
                           scenario=self.scenario, block_index=block_index,
                           speed_rpm=w * RPM_PER_RAD_S,
                           load_pct=self._load_pct(shaft),
                           target_load_pct=self.target_load_pct, message=self.status_message)

    def initial_msgs(self):
        return self._msgs(self.snap.prev.shaft, 0, self.start_time_s)

    def advance_msgs(self, block_index, inputs):
        t_start = float(self._last_shaft.time_s[-1])
        self._apply_alarms(block_index)
        self._apply_commands(t_start)
        cylinders = [self.cyl.decode(inputs[t], fields=CYLINDER_FIELDS) for t in topics.CYLINDERS]
        shaft = schedule.step_dyno(self.dyno, self.window(block_index), cylinders)
        self._last_shaft = shaft
        if self.stop_after_blocks and block_index >= self.stop_after_blocks:
            self.state = "STOPPED"
        shaft, diagnostics = self.monitored(block_index, t_start, shaft, topics.SHAFT, self._findings(shaft, cylinders))
        for f in self.monitor.alarms[self._own_alarms:]:
            self._queue_alarm(f.reaction, block_index + self.monitor.delay, f"{self.get_fully_qualified_name()}: "
                              f"{f.text()}")
        self._own_alarms = len(self.monitor.alarms)
        own = self.get_fully_qualified_name()
        self._warning_queue += [(block_index + self.monitor.delay, f"{own} {key}", text and f"{own}: {text}")
                                for key, text in self.monitor.warning_changes]
        return {topics.DIAGNOSTICS: diagnostics, **self._msgs(shaft, block_index, t_start)}

    # ---- limits -----------------------------------------------------------------------------------------
    def _findings(self, shaft, cylinders) -> list:
        """The dyno's limit checks of block ``shaft`` and of the cylinder blocks it was computed from."""
        lim = self.limits
        rpm = shaft.speed_rad_s * RPM_PER_RAD_S
        found = [limits.check("engine_overspeed_rpm", lim.engine_overspeed_rpm, rpm),
                 limits.check("engine_stall_rpm", lim.engine_stall_rpm, rpm),
                 limits.check("brake_fill", lim.brake_fill, shaft.brake_fill),
                 limits.check("brake_lever", lim.brake_lever, shaft.brake_lever)]
        for i, c in enumerate(cylinders, 1):
            main, pre = float(c.main_p_pa.max()) / PA_PER_BAR, float(c.pre_p_pa.max()) / PA_PER_BAR
            found.append(limits.check_extremes("main_pmax_bar", lim.main_pmax_bar, main, main, f"cylinder {i}"))
            found.append(limits.check_extremes("pre_pmax_bar", lim.pre_pmax_bar, pre, pre, f"cylinder {i}"))
        return found

    def _queue_alarm(self, reaction: str, apply_at_block: int, text: str) -> None:
        self._alarm_queue.append((apply_at_block, reaction, text))

    def _apply_alarms(self, block_index: int) -> None:
        """At the start of block ``block_index``: the alarms due (ALARM, hold; stop: STOPPED at the next block)."""
        if self._stop_at_block is not None and block_index >= self._stop_at_block and self.state != "STOPPED":
            self.state = "STOPPED"
            self.stop_after_blocks = block_index     # the lock-step ends after this block
        for at, key, text in sorted(w for w in self._warning_queue if w[0] <= block_index):
            if text:
                self._warnings[key] = text
            else:
                self._warnings.pop(key, None)
        self._warning_queue = [w for w in self._warning_queue if w[0] > block_index]
        due = [a for a in self._alarm_queue if a[0] <= block_index]
        self._alarm_queue = [a for a in self._alarm_queue if a[0] > block_index]
        for apply_at, reaction, text in sorted(due):
            if apply_at < block_index:
                self.get_logger().warning(f"alarm applied at block {block_index}, {block_index - apply_at} late: "
                                          f"{text}")
            if self.state == "STOPPED":
                return
            if not self.alarm_text:
                self.alarm_text = text
                self._cancel_ramps(f"interrupted by the alarm: {text}")
                self.dyno.set_lever(self.dyno.lever_at(float(self._last_shaft.time_s[-1])))
                self.get_logger().error(f"ALARM at block {block_index}: {text}")
            self.state = "ALARM"
            if reaction == "stop" and self._stop_at_block is None:
                self._stop_at_block = block_index + 1

    def _cancel_ramps(self, why: str) -> None:
        for entry in (self._pending_ramp, self._active):
            if entry is not None:
                self._ramp_errors[id(entry[0])] = why
        self._pending_ramp = self._active = None

    # ---- commands -------------------------------------------------------------------------------------
    def _apply_commands(self, t_start: float) -> None:
        if self._pending_ramp is not None:
            handle, cmd = self._pending_ramp
            self._pending_ramp = None
            if cmd.start_time_s < t_start:
                cmd = dataclasses.replace(cmd, start_time_s=t_start)
            try:
                self.dyno.set_lever_ramp(self._with_speed(cmd).lever_ramp(self.dyno))
            except ValueError as exc:   # the brake cannot absorb it at this speed: refuse, change nothing
                self._ramp_errors[id(handle)] = f"refused at sim time {t_start:.4f} s: {exc}"
            else:
                self._active = (handle, cmd.start_time_s, cmd.start_time_s + cmd.duration_s, cmd.target_load_pct)
        if self._active is not None:
            handle, t_ramp, t_end, target = self._active
            if t_start >= t_ramp and self.state != "RAMPING":
                self.state, self.target_load_pct = "RAMPING", target
            if t_start >= t_end:
                self._active = None
                self.state = "RUNNING"
                self._ramp_complete = True
                self._ramp_end_shaft = self._last_shaft  # the result reports this block start, not wall timing

    def _with_speed(self, cmd: RampCommand) -> RampCommand:
        """``cmd`` with reference speed 0 replaced by the current shaft speed."""
        if cmd.reference_speed_rpm != 0.0:
            return cmd
        return dataclasses.replace(cmd, reference_speed_rpm=float(self._last_shaft.speed_rad_s[-1]) * RPM_PER_RAD_S)

    def _hold_here(self) -> float:
        t = float(self._last_shaft.time_s[-1])
        self.dyno.set_lever(self.dyno.lever_at(t))
        if self.state != "ALARM":   # an alarm stays until the run ends
            self.state = "HOLD"
        return self._load_pct(self._last_shaft)

    def goal_refusal(self, goal) -> str:
        """Why LoadRamp ``goal`` is rejected ('' when it is accepted): invalid, beyond the brake, in ALARM, stopping."""
        if self.state == "ALARM" or self.alarm_text:
            return f"the bench is in ALARM ({self.alarm_text}): no ramp until a new run"
        if self.state == "STOPPED" or self.finished:
            return "the bench is stopping"
        refusal = ramp_refusal(goal.target_load_pct, goal.duration_s, goal.start_time_s, goal.reference_speed_rpm)
        if not refusal:
            at = self._with_speed(convert.ramp_command(goal))
            try:
                at.lever_ramp(self.dyno)
            except ValueError as exc:  # beyond the brake at that speed
                refusal = f"target_load_pct = {at.target_load_pct!r} at {at.reference_speed_rpm:.0f} rpm: {exc}"
        return refusal

    def _on_goal(self, goal) -> GoalResponse:
        refusal = self.goal_refusal(goal)
        if refusal:
            self.get_logger().warning(f"LoadRamp goal rejected: {refusal}")
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    async def _execute_ramp(self, handle):
        goal = handle.request
        result = LoadRamp.Result()
        cmd = convert.ramp_command(goal)
        if self._active is not None or self._pending_ramp is not None:
            result.success = False
            result.message = "a ramp is already running: cancel it or call /dyno/hold first"
            self.get_logger().warning(f"LoadRamp refused: {result.message}")
            self._goals_received += 1
            handle.abort()
            return result
        self._ramp_complete = False
        self._pending_ramp = (handle, cmd)
        self._goals_received += 1
        if goal.start_time_s > 0.0 and goal.start_time_s < float(self._last_shaft.time_s[-1]):
            self.get_logger().warning(f"LoadRamp start_time_s = {goal.start_time_s:.4f} s has passed "
                                      f"(sim time {float(self._last_shaft.time_s[-1]):.4f} s): starting now")
        feedback = LoadRamp.Feedback()
        while not self._ramp_complete:
            if not self._owns(handle) or self.finished:   # /dyno/hold or /dyno/stop took over
                handle.abort()
                result.success = False
                result.message = ("stopped: the bench is stopping" if self.finished else
                                  self._ramp_errors.pop(id(handle), "interrupted by /dyno/hold"))
                result.final_load_pct = self._load_pct(self._last_shaft)
                return result
            if handle.is_cancel_requested:
                self._pending_ramp = None
                self._active = None
                load = self._hold_here()
                handle.canceled()
                result.success, result.message, result.final_load_pct = False, "cancelled: holding", load
                return result
            shaft = self._last_shaft
            t = float(shaft.time_s[-1])
            w = float(shaft.speed_rad_s[-1])
            feedback.elapsed_s = 0.0 if self._active is None else max(0.0, t - self._active[1])
            feedback.current_load_pct = self._load_pct(shaft)
            feedback.speed_rpm = w * RPM_PER_RAD_S
            feedback.brake_lever = float(shaft.brake_lever[-1])
            feedback.brake_fill = float(shaft.brake_fill[-1])
            feedback.load_torque_nm = float(shaft.load_torque_nm[-1])
            handle.publish_feedback(feedback)
            await self._sleep_a_block()
        shaft = self._ramp_end_shaft
        w = float(shaft.speed_rad_s[-1])
        handle.succeed()
        result.success, result.message = True, "ramp complete"
        result.final_load_pct = self._load_pct(shaft)
        result.final_speed_rpm = w * RPM_PER_RAD_S
        return result

    def _load_pct(self, shaft) -> float:
        """Brake load at the end of block ``shaft``, % of the full-load torque at that speed."""
        return 100.0 * float(self.dyno.load_fraction(float(shaft.load_coefficient_nm_s2[-1]),
                                                     float(shaft.speed_rad_s[-1])))

    def _owns(self, handle) -> bool:
        """Whether goal ``handle`` is the ramp waiting for its block or the one running."""
        return any(entry is not None and entry[0] is handle for entry in (self._pending_ramp, self._active))

    async def _sleep_a_block(self) -> None:
        """Yield to the executor until the dyno has completed another block."""
        from rclpy.clock import Clock as RosClock
        from rclpy.clock import ClockType
        from rclpy.task import Future

        fut = Future()
        done = self.blocks_done

        def check():
            if self.blocks_done != done or self.finished or self.error is not None:
                timer.cancel()
                fut.set_result(True)

        timer = self.create_timer(0.01, check, clock=RosClock(clock_type=ClockType.STEADY_TIME))
        await fut
        self.destroy_timer(timer)

    def _on_hold(self, request, response):
        self._pending_ramp = None
        self._active = None
        response.load_pct = self._hold_here()
        response.success, response.message = True, f"holding at {response.load_pct:.1f} %"
        return response

    def _on_stop(self, request, response):
        self.state = "STOPPED"
        publish_blocking(self.status_pub, self._status(self._last_shaft, self.blocks_done))
        self.finished = True
        response.success, response.message = True, f"stopping after block {self.blocks_done}: {request.reason}"
        return response

    def _on_emergency_stop(self, request, response):
        """ALARM naming the reason (status and an ERROR on /diagnostics), then STOPPED: every node finishes its
        block and exits, the recorder closes the bag."""
        text = f"emergency stop: {request.reason or 'no reason given'}"
        self.get_logger().error(f"{text} (after block {self.blocks_done})")
        self._cancel_ramps(f"interrupted by the {text}")
        self.alarm_text = self.alarm_text or text
        self.state = "ALARM"
        publish_blocking(self._diag, self.monitor.event(self.blocks_done, self._block_time_s, text))
        publish_blocking(self.status_pub, self._status(self._last_shaft, self.blocks_done))
        self.state = "STOPPED"
        publish_blocking(self.status_pub, self._status(self._last_shaft, self.blocks_done))
        self.finished = True
        response.success, response.message = True, f"{text}: stopping after block {self.blocks_done}"
        return response
