# The paper's second parametric study (Fig. 9): static injection timing 144 / 154 (nominal) / 164 deg CA
# (paper axis, 180 = firing TDC; 154 = 26 deg bTDC) at the nominal point (1180 rpm, 75 % load).
name: injection_timing
title: "Static injection timing 144 / 154 / 164 deg CA at 1180 rpm, 75 % load (Fig. 9)"
scenario: config/scenarios/steady.yaml
set:
  speed_rpm: 1180
  load_pct: 75
grid:
  fuel_pump.static_timing_deg: [144.0, 154.0, 164.0]
figures: [irreversibility, trends]
