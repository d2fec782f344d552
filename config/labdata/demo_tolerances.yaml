# Tolerances of `make demo`'s final comparison (tests/data/demo_lab.mf4 against the demo bag, map
# config/labdata/test_bed.yaml): bench_labdata.compare documents the keys. A lab's CI gates on the exit
# code of `bench compare ... --tolerances FILE` (1 when a figure exceeds its bound).
channels:
  speed_rpm: {rmse: 5.0, mean_error: 2.0}
  brake_torque_nm: {mean_error: 40.0}      # the demo file's torque transducer reads 2 % high (~20 N m)
  boost_bar: {max_abs_error: 0.02}
pressure:
  "*": {pmax_bar: 2.0, pmax_angle_deg: 2.0, imep_bar: 0.2, mfb50_deg: 2.0}
