# Channel map of a bench bag exported with `bench export BAG --format mdf4 --topics /daq/time /daq/crank`
# (docs/labdata.md walk-through): the exported DAQ channels keep their bench names; the crank-angle group is
# on the engine angle, whose 180 degCA is cylinder 1's firing TDC (cylinder 1 is at phi = 0 at engine 0).
description: the bench's own DAQ channels, exported to MDF4
channels:
  speed_rpm:            {bench: speed_rpm}
  air_flow_kg_s:        {bench: air_flow_kg_s}
  exhaust_manifold_t_k: {bench: exhaust_manifold_t_k}
  intake_manifold_t_k:  {bench: intake_manifold_t_k}
  cyl1_main_p:          {cylinder: 1, chamber: main}
  cyl1_pre_p:           {cylinder: 1, chamber: pre}
  cyl1_intake_p:        {bench: cyl1_intake_p}    # the port pressures: the trapped mass from the gas exchange
  cyl1_exhaust_p:       {bench: cyl1_exhaust_p}
crank:
  tdc_deg: 180.0
  cycle_offset: 0
  tdc_fit: false
