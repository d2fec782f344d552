# Channel map of `make demo`'s final comparison: tests/data/demo_lab.mf4 (scripts/make_demo_lab.py) against
# the demo bag. Keys: bench_labdata.channel_map (docstring) and docs/labdata.md.
description: demo lab file, test-bed time channels at 200 Hz and cylinder-1 indicated pressure at 1 degCA
channels:
  n_eng:   {bench: speed_rpm, unit: rpm}
  M_brake: {bench: brake_torque_nm, unit: N m}
  p_boost: {bench: boost_bar, unit: kPa}          # the file has boost in kPa: converted to bar
  p_cyl1:  {cylinder: 1, chamber: main, unit: bar}
crank:
  tdc_deg: 0.0          # the indicating system's crank angle of cylinder 1's firing TDC
  cycle_offset: 0       # its cycle counter is the bench's (in steady running all cycles look alike)
  tdc_fit: true
  tdc_fit_window_deg: [-60.0, 60.0]
time:
  align: xcorr          # shift of best correlation of the speed trace (the load ramp moves it)
  channel: n_eng
  max_shift_s: 0.2
