# A steady-state map like the paper's Fig. 2: bmep, bsfc, boost (absolute) and T/C speed over the speeds
# 1000 / 1250 / 1500 rpm and loads 20 -> 90 % of the full-load torque at each speed.
name: speed_load_map
title: "Speed x load map, 1000-1500 rpm, 20-90 % load (Fig. 2)"
scenario: config/scenarios/steady.yaml
grid:
  speed_rpm: [1000, 1250, 1500]
  load_pct: [20, 40, 60, 80, 90]
figures: [map, trends]
