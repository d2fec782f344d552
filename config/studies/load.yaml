# The paper's third parametric study (Fig. 10): engine load from 10 to 100 % of the full-load torque at
# 1180 rpm (100 % = rack at the full-load stop).
name: load
title: "Engine load 10 -> 100 % at 1180 rpm (Fig. 10)"
scenario: config/scenarios/steady.yaml
set:
  speed_rpm: 1180
grid:
  load_pct: {start: 10, stop: 100, step: 10}
figures: [irreversibility, trends]
