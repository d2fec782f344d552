# The paper's first parametric study (Fig. 8): the prechamber diameter from Table 1's 43.6 mm (a sphere of
# 1/64 of the swept volume) to 60 mm, at the nominal point (1180 rpm, 75 % load). Format: bench_studies.spec.
name: prechamber_diameter
title: "Prechamber diameter 43.6 -> 60 mm at 1180 rpm, 75 % load (Fig. 8)"
scenario: config/scenarios/steady.yaml
set:
  speed_rpm: 1180
  load_pct: 75
grid:
  engine.prechamber_diameter_m: [0.043578, 0.060]
figures: [irreversibility, trends]
