# MWM TbRHS 518S on a Schenck hydraulic brake (SAE 2005-01-1131, Table 1) and every calibrated constant.
# One section per component; each section loads into the dataclass named in its comment and is validated
# there. Values tagged "Table 1" are the paper's data; "derived" follow from them; "assumed" are engineering
# choices (MODEL.md [A]); "calibrated" were fitted, and the comment says to what.

engine:                       # sim_core.geometry.EngineGeometry
  bore_m: 0.140               # Table 1
  stroke_m: 0.180             # Table 1
  compression_ratio: 17.7     # Table 1 (whole cylinder, prechamber included)
  conrod_to_crank_ratio: 3.7  # assumed (MODEL.md 3)
  prechamber_diameter_m: 0.043578   # Table 1 (sphere, 43.332 cm3 = 1/64 of the swept volume)
  throat_hole_diameter_m: 0.005     # Table 1: two holes of 5 mm
  throat_hole_count: 2              # Table 1
  n_cylinders: 6
  firing_order: [1, 5, 3, 6, 2, 4]  # assumed (MODEL.md 1)
  ivo_deg: 489.0              # Table 1: 51 deg bTDC of gas-exchange TDC (540) on the paper's axis
  ivc_deg: 60.0               # Table 1: 60 deg aBDC
  evo_deg: 296.0              # Table 1: 64 deg bBDC (360)
  evc_deg: 587.0              # Table 1: 47 deg aTDC (540)
