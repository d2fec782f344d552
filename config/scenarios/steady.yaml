# Steady state at a speed and load: dyno speed hold, rack by a slow outer controller on the cycle-mean brake
# torque (rack at the full-load stop for load_pct = 100), run to cyclic convergence.
# Keys: sim_core.run.scenario_config.Scenario. Override with `bench run ... --set key=value`; engine parameters
# as --set <engine.yaml section>.<key>=value.
kind: steady
speed_rpm: 1180          # paper's nominal point
load_pct: 75             # % of the full-load torque at speed_rpm (dyno.full_load_torque_*)
block_deg: 10            # Jacobi block size K in deg CA (1 = strict per-degree lock-step); must divide 720
min_cycles: 6            # engine cycles (720 deg) at least
max_cycles: 200          # give up (converged: false) after this many
tolerance: 1.0e-3        # cycle-to-cycle relative change of imep, speed, boost (and torque error) < 0.1 %
converged_cycles: 3      # ... for this many consecutive cycles (spread over the last 4 cycles < tolerance)
torque_gain: 0.7         # outer rack controller: fraction of the secant step per update
torque_control_every: 2  # engine cycles between rack updates (the cycle after a change is mixed)
record_cycles: 2         # last engine cycles written per degree (per_degree.csv, results.npz)
