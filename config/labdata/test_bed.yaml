# Channel map of a test-bed export (names as a test-bed DAQ and an indicating system would write them) onto
# the bench's DAQ channels. Loaded by bench_labdata.channel_map.load_map (its docstring and docs/labdata.md
# describe every key). Used by `bench compare` and `bench analyse-pressure` with the files in tests/data/.
description: test-bed time channels and cylinder-1 indicated pressure (1 degCA, 0 = firing TDC)
channels:
  n_eng:   {bench: speed_rpm, unit: rpm}
  M_brake: {bench: brake_torque_nm, unit: N m}
  p_boost: {bench: boost_bar, unit: kPa}          # the export writes boost in kPa: converted to bar
  p_cyl1:  {cylinder: 1, chamber: main, unit: bar}
crank:
  tdc_deg: 0.0          # the indicating system's crank angle of cylinder 1's firing TDC
  tdc_fit: true         # fit the TDC offset on -60..+60 degCA (shape match against the bench trace)
  tdc_fit_window_deg: [-60.0, 60.0]
time:
  align: xcorr          # shift of best correlation of the speed trace
  channel: n_eng
  max_shift_s: 0.2
