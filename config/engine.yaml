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
  # MODEL.md 5: rated fuel ~205 mg/cycle/cyl at the full-load stop. Calibrated (plant integration, full load
  # at 1500 rpm) to Table 1's 236 kW: 196.2 mg gives 236.4 kW with the combustion and heat-transfer constants
  # below (fitted at the nominal point); 201 mg would give 242.7 kW
  rated_delivery_kg: 1.962e-4
  rated_speed_rpm: 1500.0     # Table 1
  zero_delivery_rack_mm: 2.0  # assumed: effective stroke that only compresses the line (no needle lift)
  # delivery factor 1 + a1 d + a2 d^2, d = N/1500 - 1. Calibrated (plant integration, full plant at the
  # full-load stop): 0.988 at 1250 rpm -> Table 1's 1520 N m (model 1515.6), and 0.906 at 1000 rpm -> the
  # dyno's assumed 1400 N m (model 1393.6; Table 1's maximum torque is at 1250 rpm)
  speed_coeff_1: -0.138
  speed_coeff_2: -1.26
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
  load_cell_bandwidth_hz: 8.0 # assumed (MODEL.md 6: 5-10 Hz): first-order low-pass of the trunnion reading
  full_load_speed_rpm: [1000.0, 1250.0, 1500.0]
  # Table 1: 1520 N m at 1250 rpm, 236 kW at 1500 rpm = 1502.4 N m; 1000 rpm: ASSUMED 1400 N m (turbo
  # diesel torque falls ~8 % below the maximum-torque speed as boost drops)
  full_load_torque_nm: [1400.0, 1520.0, 1502.4]

valves:                       # sim_core.cylinder.geometry.ValveParams  (MODEL.md 3)
  intake_diameter_m: 0.050    # assumed (MODEL.md 3): inlet head 50 mm
  intake_max_lift_m: 0.013    # assumed: 13 mm
  exhaust_diameter_m: 0.045   # assumed: exhaust head 45 mm
  exhaust_max_lift_m: 0.0125  # assumed: 12.5 mm
  intake_valve_count: 1       # assumed: one inlet and one exhaust valve per cylinder
  exhaust_valve_count: 1
  cd_closed: 0.7              # assumed (MODEL.md 3): C_D(L/D) falls from 0.7 at small lift ...
  cd_open: 0.5                # ... to 0.5
  ld_full: 0.25               # ... reached at L/D = 0.25 (full lift), constant beyond

throat:                       # sim_core.cylinder.flow.ThroatParams  (holes: engine.throat_hole_*)
  discharge_coefficient: 0.8  # assumed (MODEL.md 3)

combustion:                   # sim_core.cylinder.combustion.CombustionParams  (paper Eqs. 1-3)
  # Calibrated (2026-12-15, before MODEL.md 9 retired the 94 % main-chamber share as a target; the
  # recalibration to the paper's behaviour is issue 11) with heat_transfer and the full plant to the paper's
  # nominal point (1180 rpm, 75 % load, `bench run config/scenarios/steady.yaml --analyse`): main-chamber share
  # of the irreversibilities 94 %,
  # prechamber share of the heat-loss term 8 %, work 42.24 %, heat loss 17.9 % of the fuel availability
  # (model: 93.2 / 7.0 / 40.9 / 16.5), and the main-chamber pmax of Fig. 3 (axis 40-80 bar; model 63 bar after
  # the 10 -> 75 % ramp). A prechamber that ignites (pre_k2 >= 1.5e4) burns the O2 it holds and draws in,
  # 17-26 % of the fuel: main share 76-82 %, prechamber heat share 14-25 %, pmax 104-138 bar. pre_k2 = 8e3
  # keeps the prechamber reaction slow: it burns 5 % of the fuel and expels the rest, prepared, into the main
  # chamber, where it burns just after TDC (10/50/90 % at 188/198/204 deg). Sweep: scripts/sweep_nominal.py,
  # docs/validation.md; the throat-flow figure (26 %) is missed at every value (at most 15 %).
  pre_k1_ref: 0.2             # calibrated, 1/(degCA bar^m)
  pre_k2: 8.0e+3              # calibrated (see above), rpm K^0.5/(bar degCA)
  pre_activation_t_k: 8000.0  # literature range 7000-12000 K (MODEL.md 3)
  main_k1_ref: 0.1            # calibrated (first cylinder calibration; the prepared fuel reaches the main
                              # chamber through the throat, so this barely matters now)
  # calibrated: 2e7 burned what arrived through the throat at once; at low load and high speed (1500 rpm,
  # 25 %) that came in bursts of ~20 mg in one degree (pmax 70 bar, above the 60 bar at 75 % load). 2e6 burns
  # it over a few degrees (1500 rpm, 25 %: peak 200 J/deg of fuel availability, pmax 56 bar) and costs the
  # nominal work 0.1 point
  main_k2: 2.0e+6
  main_activation_t_k: 8000.0 # literature range
  exponent_x: 0.5             # literature (Whitehouse & Way)
  exponent_m: 0.4             # literature (Whitehouse & Way)
  smd_ref_um: 50.7            # Hiroyasu SMD at the nominal point (rho_pre 10.7 kg/m3 at SOI): K1 = K1_ref there
  fuel_density_kg_m3: 830.0   # for V_tot in Eq. 3, the same liquid density as the fuel_pump model
  # calibrated [A]: the unburned fuel leaves the prechamber at 50x its share of the outflowing gas (the
  # fuel-rich jet: the prepared fuel goes out with the first few % of the gas); with plain proportionality
  # (1.0) it is held in the prechamber until late in the expansion. Fitted to the nominal work (20 -> 50:
  # +0.2 % of the fuel availability; the effect saturates, 100 gives +0.15 more)
  throat_fuel_carry_factor: 50.0

heat_transfer:                # sim_core.cylinder.heat_transfer.HeatTransferParams  (paper Eq. 4)
  # Calibrated with the combustion constants above to the nominal point's heat-loss term (17.9 % of the fuel
  # availability; model 16.5 %) and the prechamber's 8 % share of it (model 7.0 %). The prechamber constant is
  # above the main chamber's, as the literature and the paper ("greater values of the Annand constants" in the
  # turbulent prechamber) have it.
  a_main: 0.325               # calibrated (see above); Re and lambda/D with the bore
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
  min_substeps_combustion: 16 # while injecting or burning: the fuel carried through the throat burns as it
                              # arrives, and the burst-pressure-flow loop is stiff. 16 keeps work within 0.01 %
                              # and the throat flow within 3 % of a 4x finer solution; 2 burned the fuel in
                              # bursts that reversed the throat every other degree (test_cylinder.py)
  max_substeps_per_deg: 64
  stability_factor: 1.0       # max (dt x largest linearised flow eigenvalue), RK2 stable below 2
  flow_linear_fraction: 0.01  # restriction flow linear in dp below 1 % of the upstream pressure
  throat_flux_limiter: true   # implicit damping of the throat flow only where the explicit step would be unstable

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
    effective_area_m2: 2.3e-3 # equivalent nozzle C_d A; calibrated (plant integration): rated 1500 rpm full load
                              # 238 kW (Table 1: 236) at 205 mg, boost 1.51 bar abs (Fig. 2 axis 1.0-1.7), T/C
                              # 36 400 rpm (<= 45 000); 1250 rpm: 1508 N m, 1.26 bar
    wheel_diameter_m: 0.135   # assumed; BSR ~0.67 at rated
    eta_max: 0.72             # assumed (total-to-static, steady flow)
    bsr_opt: 0.7              # literature 0.6-0.7 for radial turbines
    eta_min: 0.05             # floor where the BSR parabola would go negative
  aftercooler:                # sim_core.airpath.aftercooler.AftercoolerParams
    effectiveness: 0.8        # MODEL.md 7: 0.75-0.85
    coolant_t_k: 300.0        # assumed: cooling water ~300 K
    pressure_drop_ref_pa: 3000.0  # assumed: 30 mbar at rated air flow
    mass_flow_ref_kg_s: 0.35
