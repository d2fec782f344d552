# Second-law terms of one control volume (main chamber or prechamber), Eqs. 7-13. The whole cylinder is
# main + prechamber term by term (the throat terms cancel). In AvailabilityRates these are per-degree rates
# [J/degCA] (K samples); in AvailabilityCycle cumulative values over the cycle [J] (one sample each).
# The prechamber's work, intake, exhaust and throat arrays are empty: it has constant volume and no valves,
# and its throat term is the main chamber's with the sign reversed.
float64[] work_j                # work availability transfer, -(p - p0) dV (main chamber only)
float64[] heat_j                # heat-loss availability transfer, -(1 - T0/T) dQ
float64[] fuel_j                # fuel chemical availability burned, a_fch dm_fb
float64[] intake_flow_j         # flow availability in through the inlet valve (main chamber only)
float64[] exhaust_flow_j        # flow availability out through the exhaust valve (main chamber only)
float64[] throat_flow_j         # flow availability prechamber -> main chamber, into the main chamber (main only; the prechamber's is its negative)
float64[] control_volume_j      # change of the control-volume availability dA
float64[] irreversibility_j     # irreversibility (balance residual)
float64[] irreversibility_entropy_j  # independent route: T0 * entropy generation
