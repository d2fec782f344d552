# Bench state, published by the dyno node on change and once per engine cycle.
builtin_interfaces/Time stamp   # simulation time (sim clock)
string state                    # RUNNING | RAMPING | HOLD | ALARM (a limit alarm or an emergency stop; latched) | STOPPED; IDLE: no run (never sent by the dyno)
string scenario                 # scenario name
uint64 block_index              # index of the last block completed
float64 speed_rpm               # current engine speed [rpm]
float64 load_pct                # current brake load [% of full-load torque at speed]
float64 target_load_pct         # commanded load [%]
string message                  # the alarm that put the bench in ALARM (kept until the run ends), else "WARN " + the limit warnings in force, else empty
