# Bench state, published by the dyno node on change and once per engine cycle.
builtin_interfaces/Time stamp   # simulation time (sim clock)
string state                    # IDLE | RUNNING | RAMPING | HOLDING | STOPPED | FAULT
string scenario                 # scenario name
uint64 block_index              # index of the last block completed
float64 speed_rpm               # current engine speed [rpm]
float64 load_pct                # current brake load [% of full-load torque at speed]
float64 target_load_pct         # commanded load [%]
string message                  # human-readable detail (fault text when state = FAULT)
