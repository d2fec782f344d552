# Second-law terms of one control volume (main chamber, prechamber or whole cylinder), Eqs. 7-13.
# In AvailabilityRates these are per-degree rates [J/degCA] (K samples); in AvailabilityCycle cumulative
# values over the cycle [J] (one sample each).
float64[] work_j                # work availability transfer, -(p - p0) dV (main/cylinder only)
float64[] heat_j                # heat-loss availability transfer, -(1 - T0/T) dQ
float64[] fuel_j                # fuel chemical availability burned, a_fch dm_fb
float64[] intake_flow_j         # flow availability in through the inlet valve
float64[] exhaust_flow_j        # flow availability out through the exhaust valve
float64[] throat_flow_j         # flow availability prechamber -> main chamber (sign as seen by the volume)
float64[] control_volume_j      # change of the control-volume availability dA
float64[] irreversibility_j     # irreversibility (balance residual)
float64[] irreversibility_entropy_j  # independent route: T0 * entropy generation
