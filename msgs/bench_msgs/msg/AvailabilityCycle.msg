# Cumulative availability terms of one cylinder over one of its cycles [J] and as % of fuel availability.
builtin_interfaces/Time stamp   # simulation time (sim clock)
uint8 cylinder                  # cylinder number 1..6
int32 cycle                     # cylinder cycle index
float64 fuel_availability_injected_j  # a_fch * fuel injected in the cycle [J]
float64 fuel_availability_burned_j    # a_fch * fuel burned in the cycle [J]
AvailabilityTerms main           # one sample each: cumulative over the cycle [J]
AvailabilityTerms pre           # prechamber terms; the whole cylinder is main + pre (as in AvailabilityRates)
float64 work_pct                 # % of injected fuel availability
float64 heat_loss_pct           # heat-loss availability, % of injected fuel availability
float64 irreversibility_pct     # irreversibilities, % of injected fuel availability
float64 main_irreversibility_share_pct  # main chamber share of the irreversibilities [%]
float64 prechamber_heat_loss_share_pct  # prechamber share of the heat-loss availability [%]
float64 throat_flow_availability_pct  # cumulative prechamber <-> main flow availability, % of injected fuel availability
float64 exhaust_pct  # flow availability leaving the cylinder through the exhaust valves (net of back-flow), % of injected fuel availability
float64 cycle_closure_pct        # sum of dA over the cycle, % of fuel availability
float64 entropy_route_mismatch_pct  # balance-residual vs T0*S_gen irreversibility mismatch, % of cumulative irreversibility
