# Plant-wide availability balance of one engine cycle (720 deg of engine angle): cylinders, manifolds,
# compressor, aftercooler, turbine, T/C and engine shaft (sim_core.second_law.plant_balance, docs/second_law.md).
builtin_interfaces/Time stamp   # simulation time at the end of the engine cycle (sim clock)
float64 start_deg               # engine angle at the start of the cycle [degCA]
float64 end_deg                 # engine angle at the end of the cycle [degCA]
float64 fuel_availability_injected_j  # a_fch * fuel injected into the six cylinders in the cycle [J]
float64 brake_work_pct          # work absorbed by the brake (incl. the dyno's speed-hold work), % of injected fuel availability
float64 exhaust_to_ambient_pct  # flow availability leaving the turbine to the ambient, % of injected fuel availability
float64 plant_irreversibility_pct  # cylinders + manifolds + compressor + aftercooler + turbine + T/C bearings, % of injected fuel availability
float64 closure_pct             # fuel - every output, irreversibility and stored change, % of injected fuel availability
string[] names                  # term names (the _j keys of the balance without the suffix)
float64[] values_j              # the term values over the cycle [J], one per name
