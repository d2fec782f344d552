# Limit monitoring of the bench (bench_nodes.limits; docs/reliability.md). Each quantity: warn and alarm levels
# (high side: the block maximum is compared, low side: the block minimum) and the reaction to its alarm:
#   hold      the brake lever is held where it is (a ramp is cancelled); bench state ALARM
#   fuel_cut  hold, and the governor speed lever of the fuel pump goes to 0
#   stop      controlled stop: every node finishes its block and exits, the recorder closes the bag
# A warning goes to /diagnostics (WARN, naming the quantity, the value and the level) and /bench/status.
# Which node checks what: the dyno the engine speed, the brake and the cylinders' pmax (from the cylinder states
# it receives), the turbocharger the exhaust temperature and the T/C speed, the daq its time channels, every
# physics node its own published state for NaN / inf.
engine_overspeed_rpm:       # high idle is ~1780 rpm at governor lever 1 (config/engine.yaml)
  warn_high: 1850.0
  alarm_high: 1950.0
  reaction: fuel_cut
engine_stall_rpm:           # lever 0 holds full load at ~610 rpm
  warn_low: 550.0
  alarm_low: 450.0
  reaction: stop
main_pmax_bar:              # nominal 91 bar at 1180 rpm, 75 % (docs/validation.md)
  warn_high: 140.0
  alarm_high: 160.0
  reaction: fuel_cut
pre_pmax_bar:
  warn_high: 140.0
  alarm_high: 160.0
  reaction: fuel_cut
exhaust_t_k:                # exhaust manifold gas temperature
  warn_high: 1000.0
  alarm_high: 1100.0
  reaction: fuel_cut
tc_speed_rpm:
  warn_high: 90000.0
  alarm_high: 100000.0
  reaction: fuel_cut
brake_fill:                 # water fill of the casing, 0..1
  alarm_low: 0.0
  alarm_high: 1.0
  reaction: hold
brake_lever:                # 0..1
  alarm_low: 0.0
  alarm_high: 1.0
  reaction: hold
nonfinite:                  # NaN or inf in any published state
  reaction: stop
daq_channels:               # /daq/time channels (names of sim_core.measures.daq_channels.TIME_NAMES)
  speed_rpm:
    warn_low: 550.0
    warn_high: 1850.0
    reaction: hold
  boost_bar:
    warn_high: 4.0
    alarm_high: 5.0
    reaction: fuel_cut
monitoring:
  diagnostics_period_s: 1.0   # each node's /diagnostics summary, every 1 s of simulated time (a block boundary)
