# The paper's transient (Fig. 3): steady 1180 rpm at 10 % load, then the brake lever ramps in ramp_time_s to
# the lever whose steady water fill absorbs 75 % of the full-load torque at 1180 rpm; governor free (fixed
# speed lever). The load follows the brake's fill (config/engine.yaml dyno: dead time, fill lag), so it builds
# over ~20 cycles after the lever ramp; the run is settled (< 0.01 rpm per cycle) by ~cycle 50.
# Keys: sim_core.run.scenario_config.Scenario.
kind: load_ramp
speed_rpm: 1180          # initial steady state ...
load_pct: 10             # ... at 10 % load
block_deg: 10
min_cycles: 6
max_cycles: 200
tolerance: 1.0e-3
converged_cycles: 3
torque_gain: 0.7
torque_control_every: 2
target_load_pct: 75      # final brake setting: k_L of 75 % full load ...
target_load_speed_rpm: 1180   # ... evaluated at this speed (k_L = 0.75 T_fl(1180) / w(1180)^2)
ramp_time_s: 0.2         # lever ramp duration (the paper lengthened it to match the real brake)
ramp_start_cycle: 1      # engine cycles after releasing the speed hold
transient_cycles: 70     # >= 65: settled by ~50 (paper's Fig. 3 axis runs 150: --set transient_cycles=150)
record_cycles: 2
