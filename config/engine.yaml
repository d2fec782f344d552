# MWM TbRHS 518S on a Schenck hydraulic brake (SAE 2005-01-1131, Table 1) and every calibrated constant.
# One section per component; each section loads into the dataclass named in its comment and is validated
# there. Values tagged "Table 1" are the paper's data; "derived" follow from them; "assumed" are engineering
# choices (MODEL.md [A]); "calibrated" were fitted, and the comment says to what.

engine:                       # sim_core.cylinder.geometry.EngineGeometry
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

fuel_pump:                    # sim_core.fuel_system.fuel_pump.FuelPumpParams  (delivery-map model, MODEL.md 5)
  static_timing_deg: 154.0    # paper: static injection timing 154 degCA = 26 deg bTDC (port closure)
  # MODEL.md 5: rated fuel ~205 mg/cycle/cyl at the full-load stop; fitted with the rest (Table 1's 236 kW)
  # fitted (scripts/calibrate_plant.py --fit, issue 11) to every target of docs/validation.md 'Multi-point calibration' at once
  rated_delivery_kg: 0.0001899
  rated_speed_rpm: 1500.0     # Table 1
  zero_delivery_rack_mm: 2.0  # assumed: effective stroke that only compresses the line (no needle lift)
  # delivery factor 1 + a1 d + a2 d^2, d = N/1500 - 1. a1 from the first plant calibration (1000 rpm's assumed
  # 1400 N m with a2 = -1.26; not refitted); a2 fitted with the rest (Table 1's 1520 N m at 1250 rpm): the
  # factor is 0.9955 at 1250 rpm and 0.936 at 1000 rpm
  speed_coeff_1: -0.138
  # fitted (scripts/calibrate_plant.py --fit, issue 11) to every target of docs/validation.md 'Multi-point calibration' at once
  speed_coeff_2: -0.99
  pipe_length_m: 0.6          # assumed: typical in-line pump high-pressure pipe
  fuel_sound_speed_m_s: 1400.0   # diesel fuel at line pressure (literature 1300-1450 m/s)
  line_volume_m3: 2.5e-6      # assumed: 2 mm bore x 0.6 m pipe (1.9 cm3) + valve holder and nozzle
  fuel_bulk_modulus_pa: 1.5e+9 # diesel fuel, literature
  residual_pressure_pa: 4.0e+6 # assumed: residual line pressure left by the retraction delivery valve
  opening_pressure_pa: 1.2e+7 # Table 1: injector opening pressure 120 bar
  plunger_diameter_m: 0.012   # assumed: PE-P size for ~250 mm3/stroke
  plunger_lift_per_deg_mm: 0.09   # assumed cam velocity (0.18 mm/deg cam); gives ~26 degCA at rated fuel
  fuel_density_kg_m3: 830.0   # diesel/dodecane-like liquid at 40 C
  nozzle_hole_diameter_m: 0.001   # Table 1: pintle, one hole of 1 mm
  nozzle_cd: 0.7              # assumed, literature 0.6-0.8
  needle_closing_deg: 2.0     # assumed: needle closing tail after spill
  min_mean_dp_pa: 6.0e+6      # assumed: needle open only while sac p >~ opening p; ~60 bar in prechamber
  # map: the calibrated delivery map above (half-sine rate); moc: the injection line of `fuel_line` (pump chamber,
  # delivery valve, pipe by characteristics, injector) integrated inside each cylinder's block (docs/plant.md)
  model: map

fuel_line:                    # sim_core.fuel_system.line_params.FuelLineParams  (fuel_pump.model: moc; docs/plant.md)
  # fuel: Murnaghan equation of state K = K0 + K' p, Barus viscosity; assumed values inside the published range for
  # diesel fuel at ~40 C (rho0 820-840, K0 1.4-1.8 GPa, K' 5-11, nu0 2.5-3.5 mm2/s, alpha 10-25 /GPa)
  fuel_density_kg_m3: 830.0   # same as fuel_pump.fuel_density_kg_m3
  fuel_bulk_modulus_pa: 1.55e+9
  fuel_bulk_modulus_slope: 7.0
  fuel_vapour_pressure_pa: 1.0e+3
  fuel_viscosity_m2_s: 3.0e-6
  fuel_viscosity_pressure_coeff_per_pa: 1.5e-8
  # pump element, ASSUMED for the PE-P size (12 mm plunger as fuel_pump; 10 mm cam lift, harmonic flanks over
  # 150 degCA: 0.096 mm/degCA at port closure, the map's 0.09); port closure at 3 mm lift = phi 154 deg, the
  # paper's static timing (cam_rise_start_deg solves h(154) = port_closure_lift_m)
  cam_rise_start_deg: 98.66
  cam_rise_deg: 150.0
  cam_lift_m: 0.010
  plunger_diameter_m: 0.012
  port_closure_lift_m: 0.003
  port_diameter_m: 0.0035     # assumed: each of the fill and spill ports (2 x 3.5 mm, 19.2 mm2 together)
  port_count: 2               # assumed: a helix on each side (larger PE-P elements, for balance): both spill
  port_cd: 0.7                # assumed
  gallery_pressure_pa: 2.0e+5 # assumed feed pressure
  # helix: calibrated (scripts/calibrate_fuel_line.py, stand-alone line against 60 bar) to the delivery map at the
  # full-load stop (and 8, 10 mm) at 1250 and 1500 rpm (slope 0.20598, zero 2.730), then z0 moved so the engine's
  # full-load fuel matches the map (scripts/fuel_line_steady.py, 2026-12-25, numerics mended, two ports:
  # 191.10 / 188.33 mg against the map's 189.05 / 189.90 mg; 1522.6 N m, 239.5 kW; since the spray's gas density is
  # taken at the needle's first lift: 191.36 / 188.63 mg, 1522.8 N m, 239.7 kW)
  zero_delivery_rack_mm: 2.57  # the engine's line delivers ~1.5 % less than stand-alone against 60 bar (its
  # prechamber rises from 18 to 117 bar over an injection); 4.59 before issue 11's engine, 4.0 with the old
  # numerics, 3.465 with one lumped 5 mm port
  effective_stroke_per_rack_mm: 0.20598
  chamber_dead_volume_m3: 1.2e-6  # assumed
  # delivery valve with retraction collar, ASSUMED (6 mm guide, 1.2 mm lift, 0.3 mm retraction stroke = 8.5 mm3)
  valve_guide_diameter_m: 0.006
  valve_mass_kg: 0.003
  valve_preload_n: 15.0       # ~5 bar opening differential
  valve_rate_n_per_m: 2.0e+4
  valve_damping_n_s_per_m: 20.0
  valve_max_lift_m: 0.0012
  valve_retraction_lift_m: 0.0003
  valve_cd: 0.7
  valve_passage_area_m2: 1.5e-5
  delivery_chamber_volume_m3: 8.0e-7   # valve holder, line side (assumed)
  # high-pressure pipe, ASSUMED (fuel_pump: 0.6 m; 2 mm bore); 16 cells of 37.5 mm, Courant 0.95 at 600 bar
  pipe_length_m: 0.6
  pipe_inner_diameter_m: 0.002
  pipe_cells: 16
  courant: 0.95
  max_pressure_pa: 6.0e+7     # Courant step at 600 bar (peaks 250-390 bar; C stays < 1 up to ~900 bar)
  # injector: Table 1 nozzle (pintle, one 1 mm hole, opening pressure 120 bar); needle and volumes ASSUMED
  opening_pressure_pa: 1.2e+7
  needle_guide_diameter_m: 0.006
  needle_seat_diameter_m: 0.003
  needle_mass_kg: 0.005
  needle_rate_n_per_m: 1.0e+5
  needle_damping_n_s_per_m: 13.0   # damping ratio ~0.3
  needle_max_lift_m: 0.0005
  seat_cd: 0.8
  hole_diameter_m: 0.001      # Table 1
  hole_cd: 0.7                # as fuel_pump.nozzle_cd
  nozzle_chamber_volume_m3: 2.0e-7
  sac_volume_m3: 1.0e-9
  linear_dp_pa: 1.0e+4        # orifice flows linear below 0.1 bar (numerics)
  window_start_deg: 135.0     # line integrated over phi 135-250 deg (+ up to 60 while the needle is open)
  window_end_deg: 250.0
  initial_pressure_pa: 4.0e+6 # line at rest at the start (the map's residual pressure)
  settle_between_injections: true  # the sealed line at one pressure when the window closes: its waves damp in
  # ~10 ms (Stokes layer of a 2 mm bore at ~600 Hz), the frozen rest of the cycle lasts >= 40 ms (docs/plant.md)

governor:                     # sim_core.fuel_system.governor.GovernorParams  (paper Eq. 6; z mm, t s, w engine rad/s)
  # calibrated to design targets (no transient data here): natural frequency sqrt(-c2 - c4 w^2) = 30 rad/s
  # at 1500 rpm (21 rad/s at 1000), damping ratio -c1/(2 wn) = 0.70 at 1500 rpm (0.98 at 1000): settles in
  # ~0.2 s (< 2 cycles); droop 8.0 % at 1500 rpm, 9.1 % at 1000 rpm (full-load stop -> no-load rack)
  c1_per_s: -42.0
  c2_per_s2: -100.0           # spring (small: the flyweight term sets the speed-dependent stiffness)
  c3_mm_s2_per_rad2: -1.74976 # solved with c4 for 8 % droop at 1500 rpm (tests recompute it from the ODE)
  c4_per_rad2: -0.0324228     # 800 s^-2 of stiffness at 1500 rpm
  c5_min_mm_s2: 10000.0       # lever 0: full-load equilibrium at ~610 rpm (any start speed is reachable)
  c5_max_mm_s2: 65000.0       # lever 1: no-load equilibrium at ~1780 rpm (high idle above the range)
  idle_stop_mm: 2.5           # assumed: ~5 % of rated delivery
  full_load_stop_mm: 12.0     # assumed PE-P rack travel to the full-load stop (rated 205 mg)
  no_load_rack_mm: 3.5        # assumed: ~15 % of rated fuel overcomes friction (fmep ~1.7 of 13 bar imep)

dyno:                         # sim_core.drivetrain.dyno.DynoParams  (paper Eq. 5)
  inertia_kg_m2: 15.6         # Table 1: G_tot = engine + flywheel + brake rotor (the shaft uses only this)
  rotor_inertia_kg_m2: 5.375  # paper text: the brake rotor's part of G_tot (reported, not added again)
  # water fill F -> k_L = T_L / w^2 (N m s^2): assumed map (MODEL.md 6: g(F) monotonic, here ~F^2); the steady
  # fill equals the lever (F_ss = lever, assumed), so at steady state this is the former lever -> k_L map and
  # steady results are unchanged; F = 1 absorbs full-load torque down to ~900 rpm (k_L 0.128 at 1000 rpm full
  # load; 0.0887 at 1250 rpm)
  fill_points: [0.0, 0.25, 0.5, 0.75, 1.0]
  load_coefficient_points_nm_s2: [0.0, 0.012, 0.045, 0.10, 0.20]
  # fill dynamics (MODEL.md 6: tau dF/dt = F_ss(lever(t - t_d)) - F, tau of the order of 0.5-2 s).
  # fill_time_constant_s CALIBRATED by scripts/calibrate_brake_fill.py: after the 0.2 s lever ramp of
  # config/scenarios/load_ramp.yaml (10 -> 75 % at 1180 rpm) the absorbed torque reaches 90 % of its change
  # 20 engine cycles after the ramp starts (the paper: a long, non-linear load change; Fig. 3's axis runs
  # 150 cycles; MODEL.md 6: tens of cycles). The other three are ASSUMED:
  fill_time_constant_s: 0.68  # (0.6803 s gives 20.00 cycles; tau 0.5 s: 15.2, 1.0 s: 28.5, 2.0 s: 54.9 cycles)
  drain_time_constant_s: 0.41  # assumed 0.6 x fill: the rotor pumps the water out against the outlet valve
  fill_dead_time_s: 0.1       # assumed: water transport from the inlet valve to the working compartments
  # block coupling (docs/components.md): the shaft takes each block's cylinder torques predicted from one engine
  # cycle earlier, corrected by the actual torques a block later (sim_core.cycle_predictor; blocks of at most
  # MAX_PREDICTED_BLOCK_DEG = 40 deg: longer ones take the torques a block late)
  torque_prediction: true
  load_cell_bandwidth_hz: 8.0 # assumed (MODEL.md 6: 5-10 Hz): first-order low-pass of the trunnion reading
  full_load_speed_rpm: [1000.0, 1250.0, 1500.0]
  # Table 1: 1520 N m at 1250 rpm, 236 kW at 1500 rpm = 1502.4 N m; 1000 rpm: ASSUMED 1400 N m (turbo
  # diesel torque falls ~8 % below the maximum-torque speed as boost drops)
  full_load_torque_nm: [1400.0, 1520.0, 1502.4]

valves:                       # sim_core.cylinder.geometry.ValveParams  (MODEL.md 3; cam and C_D tables: issue 11)
  intake_diameter_m: 0.050    # assumed (MODEL.md 3): inlet head 50 mm
  intake_max_lift_m: 0.013    # assumed: 13 mm
  exhaust_diameter_m: 0.045   # assumed: exhaust head 45 mm
  exhaust_max_lift_m: 0.0125  # assumed: 12.5 mm
  # assumed (issue 11): two inlet and two exhaust valves per cylinder. With one of each, the blowdown could
  # not empty a 2.77 L cylinder by BDC at any realistic cam (cylinder 1.8-2.7 bar at exhaust BDC against
  # 1.1 in the manifold, pmep -0.35 bar); a 140 mm bore head has room for four valves of these sizes
  intake_valve_count: 2
  exhaust_valve_count: 2
  cd_closed: 0.7              # linear C_D(L/D) fallback, used only where no table is given below
  cd_open: 0.5
  ld_full: 0.25
  # polydyne cam 2-40-44-48 (geometry.py): full flanks, zero velocity/acceleration/jerk at the flank ends;
  # assumed p = 40 (p = 10, the classical 2-10-14-18, and p = 24 left 1.5-1.8 bar at exhaust BDC);
  # constant-velocity lash ramps 12 deg outside the Table 1 timing, 3 % of the maximum lift (0.4 mm)
  cam_power: 40
  ramp_deg: 12.0
  ramp_height_fraction: 0.03
  # discharge coefficient on the curtain area pi D L vs L/D, assumed from typical steady-flow-bench data for
  # poppet valves (Heywood 1988 ch. 6: ~0.7 at small lift, falling as the port takes over above L/D ~ 0.15)
  intake_cd_ld_points: [0.0, 0.05, 0.10, 0.15, 0.20, 0.25, 0.30]
  intake_cd_points: [0.70, 0.68, 0.64, 0.59, 0.53, 0.47, 0.42]
  exhaust_cd_ld_points: [0.0, 0.05, 0.10, 0.15, 0.20, 0.25, 0.30]
  exhaust_cd_points: [0.72, 0.71, 0.68, 0.63, 0.57, 0.51, 0.46]

throat:                       # sim_core.cylinder.flow.ThroatParams  (holes: engine.throat_hole_*)
  discharge_coefficient: 0.8  # assumed (MODEL.md 3)
  # turbulent exchange across the throat (flow.ThroatParams): fraction of the prechamber gas swapped with
  # main-chamber gas per degree, each stream carrying its chamber's gas and fuel. Without it (0) the rich
  # prechamber keeps ~10 % of its unburned fuel to EVO (7-15 % of the injected fuel at the nominal point)
  exchange_per_deg: 0.03

combustion:                   # sim_core.cylinder.combustion.CombustionParams  (paper Eqs. 1-3)
  # issue 11: preparation-controlled, prechamber-first burn. Both reaction constants K2 are high (1e7, assumed):
  # the prepared fuel burns as soon as it is prepared, so the preparation constants K1 set the burn rate (the
  # paper: "the combustion is controlled by the preparation"). The K1 are fitted with the plant by
  # `scripts/calibrate_plant.py --fit` (scripts/calibration_fit.py) to all targets at once: Table 1, the
  # nominal work and heat loss, the burn shape, the turbocharger scales (docs/validation.md, 'Multi-point
  # calibration'). Fitted to: every target of that table (provenance line above each fitted value).
  # fitted (scripts/calibrate_plant.py --fit, issue 11) to every target of docs/validation.md 'Multi-point calibration' at once
  pre_k1_ref: 0.005785        # 1/(degCA bar^m)
  pre_k2: 1.0e+7              # assumed (see above), rpm K^0.5/(bar degCA)
  pre_activation_t_k: 8000.0  # literature range 7000-12000 K (MODEL.md 3)
  # fitted (scripts/calibrate_plant.py --fit, issue 11) to every target of docs/validation.md 'Multi-point calibration' at once
  main_k1_ref: 0.0208         # 1/(degCA bar^m); the main chamber prepares what arrives through the throat
  # assumed (see above): the prepared fuel burns as it is prepared
  main_k2: 1.0e+7
  main_activation_t_k: 8000.0 # literature range
  exponent_x: 0.5             # literature (Whitehouse & Way)
  exponent_m: 0.4             # literature (Whitehouse & Way)
  smd_ref_um: 50.7            # Hiroyasu SMD at the nominal point (rho_pre 10.7 kg/m3 at SOI): K1 = K1_ref there
  fuel_density_kg_m3: 830.0   # for V_tot in Eq. 3, the same liquid density as the fuel_pump model
  # throat transport: the pools leave a chamber in proportion to its gas outflow (no carry multiplier)

heat_transfer:                # sim_core.cylinder.heat_transfer.HeatTransferParams  (paper Eq. 4)
  # a_main fitted with the combustion constants (issue 11, the nominal heat-loss term 17.9 % among them);
  # a_pre from the first calibration (the prechamber's 8 % share of the heat loss, no longer a target, MODEL.md
  # 9). The prechamber constant is above the main chamber's, as the literature and the paper ("greater values of
  # the Annand constants" in the turbulent prechamber) have it.
  # fitted (scripts/calibrate_plant.py --fit, issue 11) to every target of docs/validation.md 'Multi-point calibration' at once
  a_main: 0.3624              # Re and lambda/D with the bore
  a_pre: 0.40                 # calibrated (see above); Re and lambda/D with D_p
  b: 0.7                      # paper / Annand
  c_radiation: 3.3e-8         # Annand, W/(m2 K4), combustion and expansion only
  liner_t_k: 420.0            # assumed (MODEL.md 3: 400-450 K)
  piston_dt_k: 50.0           # paper: piston crown T_w + 50 K
  head_dt_k: 100.0            # paper: head T_w + 100 K
  pre_dt_k: 100.0             # paper: prechamber wall T_w + 100 K

friction:                     # sim_core.cylinder.friction.FrictionParams  (Rezeka-Henein, MODEL.md 4)
  # calibrated (cylinder_standalone, rated 1500 rpm full load): fmep ~1.75 bar (mechanical efficiency ~0.87),
  # accessories ~25 %, piston group (rings + skirt) ~ valve train + bearings (~37 % each); motored at
  # 1180 rpm ~1.3 bar.  Split values per part in the comments are the rated shares.
  ring_elastic_pressure_pa: 3.0e+5  # assumed ring elastic (tension) pressure
  c_ring_viscous: 0.04        # ~18 %
  c_ring_mixed: 1.3e-4        # ~7 %, boundary lubrication near the dead centres
  c_skirt: 7.5                # ~12 %
  c_valve: 5.1                # ~13 %
  valve_lift_gain: 0.5        # spring load grows with lift
  valve_ref_rpm: 1000.0
  aux_a0: 3.0                 # accessories (oil, water, fuel pumps, fan) ~25 %
  aux_a1: 0.002
  aux_a2: 1.6e-6
  c_bearing_petroff: 0.02     # ~25 % with the load term
  c_bearing_load: 3.0e-4
  crankcase_p_pa: 1.0e+5

cylinder:                     # sim_core.cylinder.cylinder.CylinderSettings
  reciprocating_mass_kg: 5.5  # assumed: piston + rings + pin + 1/3 con-rod for a 140 mm bore
  initial_p_pa: 1.4e+5         # initial gas state in both chambers (air), before the first block
  initial_t_k: 330.0
  min_substeps_per_deg: 1     # sub-steps adapt to the flow stiffness between these bounds
  min_substeps_combustion: 16 # while injecting or burning >= 3 mg/deg (fewer in proportion below): keeps work
                              # within 0.02 % and the throat flow within 3 % of a 4x finer solution
                              # (test_cylinder.py); 8 was 0.03 % off in work
  max_substeps_per_deg: 64
  stability_factor: 1.0       # max (dt x largest linearised flow eigenvalue), RK2 stable below 2
  flow_linear_fraction: 0.01  # restriction flow linear in dp below 1 % of the upstream pressure
  throat_flux_limiter: true   # implicit damping of the throat flow only where the explicit step would be unstable
  # valve overlap (issue 11: two valves each, the limiter alone throttled the scavenging through-flow, AFR 20
  # instead of 25 at the nominal point): sub-steps that keep the step's stiffness below 1 x stability_factor
  # there, so the limiter (which acts above it) never does. 4 (until 2026-12-25) let it act on stiffness 1..4:
  # a saw-tooth of up to 20 mbar in the overlap pressure and at 40 % load AFR 32.5, T/C 15 915 rpm against
  # 34.3, 16 448 with >= 4 sub-steps per degree (1: 34.3, 16 440; nominal point within 0.2 in AFR);
  # test_cylinder.py::test_overlap_substeps_are_converged. Costs 40 % more sub-steps (1694 -> 2373 a cylinder-cycle)
  overlap_limiter_allowance: 1.0
  # block coupling (docs/components.md): the manifold pressures extrapolated from the air path's last two
  # samples over the first 10 deg of a block, then held; with turbocharger.flow_prediction K = 10 is within
  # 0.1 % of K = 1 (docs/validation.md, "Block size"); chosen for K <= 10, longer horizons over-extrapolate
  manifold_extrapolation_deg: 10.0

turbocharger:                 # sim_core.airpath.turbocharger.AirPathParams  (MODEL.md 7; KKK M4B 754/345)
  # First match (quasi-steady hand match with turbine area 1.9e-3, engine vol. eff. 0.92, exhaust manifold
  # 840 K): rated 1500 rpm full load -> boost 1.69 bar abs, T/C 41 000 rpm, air 0.36 kg/s, p_exh 1.50 bar;
  # 1500 rpm 10 % load (480 K) -> 1.05 bar. The turbine area is now set by the plant integration (below).
  ambient_p_pa: 1.0e+5        # paper: p0 = 1 bar
  ambient_t_k: 298.15         # paper: T0
  intake_volume_m3: 0.025     # assumed (MODEL.md 7: 20-30 L incl. the aftercooler)
  exhaust_volume_m3: 0.020    # assumed (MODEL.md 7: 15-25 L)
  exhaust_heat_loss_w_per_k: 10.0   # assumed: uninsulated manifold, ~0.3 m2 x ~35 W/m2K (~2 % of exh. enthalpy)
  tc_inertia_kg_m2: 7.5e-4    # Table 1
  mechanical_efficiency: 0.95 # assumed: T/C bearing losses
  min_tc_speed_rpm: 1000.0    # numerical floor of the T/C speed (never reached in normal running)
  initial_intake_p_pa: 1.3e+5 # start-up guess only (a steady-state run replaces it)
  initial_intake_t_k: 305.0
  initial_exhaust_p_pa: 1.25e+5
  initial_exhaust_t_k: 700.0
  initial_tc_speed_rpm: 30000.0
  # block coupling (docs/components.md): the manifolds take each block's cylinder flows predicted from one
  # engine cycle earlier, corrected by the actual flows a block later (sim_core.airpath.flow_predictor; blocks
  # of at most 40 deg, sim_core.cycle_predictor.MAX_PREDICTED_BLOCK_DEG: beyond it the rule diverges)
  flow_prediction: true
  compressor:                 # sim_core.airpath.compressor.CompressorParams
    map_kind: parametric      # or "table" with map_file (see config/compressor_map_example.csv)
    map_file: compressor_map_example.csv
    impeller_diameter_m: 0.135  # assumed for the M4B frame; sets T/C speed ~41 000 rpm at rated
    # speed line Psi = Psi0 (1 - (Phi/Phi_max)^2), Psi = dh_is/U^2, Phi = mdot/(rho0 U D^2): chosen so rated
    # (PR 1.72, 0.36 kg/s) sits at Phi/Phi_max = 0.55, mid-map
    head_coeff_zero_flow: 0.857
    flow_coeff_max: 0.1058
    eta_max: 0.76             # assumed, typical large automotive/industrial compressor
    flow_coeff_opt: 0.058     # peak efficiency at the rated point's flow coefficient
    tip_speed_opt_m_s: 280.0  # and near its tip speed
    eta_flow_curvature: 0.5   # eta falls 0.125 at half (or 1.5x) the optimum flow coefficient
    eta_speed_curvature: 0.3  # and 0.075 at half the optimum tip speed
    eta_min: 0.4              # floor far off the map (numerical guard; never reached near the operating line)
  turbine:                    # sim_core.airpath.turbine.TurbineParams
    # fitted (scripts/calibrate_plant.py --fit, issue 11) to every target of docs/validation.md 'Multi-point calibration' at once
    # equivalent nozzle C_d A, fitted with the rest (issue 11) to the turbocharger scales of MODEL.md 7: full
    # load 1500 rpm boost 1.5-1.7 bar abs and T/C 35 000-45 000 rpm, nominal boost 1.2-1.35 bar abs (the
    # compressor map is unchanged; map_kind: table loads a measured one)
    effective_area_m2: 0.001915
    wheel_diameter_m: 0.135   # assumed; BSR ~0.67 at rated
    eta_max: 0.72             # assumed (total-to-static, steady flow)
    bsr_opt: 0.7              # literature 0.6-0.7 for radial turbines
    eta_min: 0.05             # floor where the BSR parabola would go negative
  aftercooler:                # sim_core.airpath.aftercooler.AftercoolerParams
    effectiveness: 0.8        # MODEL.md 7: 0.75-0.85
    coolant_t_k: 300.0        # assumed: cooling water ~300 K
    pressure_drop_ref_pa: 3000.0  # assumed: 30 mbar at rated air flow
    mass_flow_ref_kg_s: 0.35
