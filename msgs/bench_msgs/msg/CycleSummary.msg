# Per engine cycle (720 degCA of engine angle) summary, published by the daq node.
builtin_interfaces/Time stamp   # simulation time at the end of the cycle
int32 cycle                     # engine cycle index
float64 speed_rpm               # cycle-mean engine speed [rpm]
float64 imep_bar                # mean over cylinders of net indicated mean effective pressure [bar]
float64 bmep_bar                # brake mean effective pressure [bar]
float64 torque_nm               # cycle-mean brake torque [N m]
float64 power_kw                # cycle-mean brake power [kW]
float64 bsfc_g_per_kwh          # brake specific fuel consumption [g/kWh]
float64 boost_bar               # cycle-mean intake manifold pressure, absolute [bar]
float64 tc_speed_rpm            # cycle-mean turbocharger speed [rpm]
float64 rack_mm                 # cycle-mean rack position [mm]
float64 load_pct                # brake torque as % of full-load torque at this speed [%]
float64[] pmax_main_bar         # per cylinder: peak main-chamber pressure [bar] (6)
float64[] pmax_pre_bar          # per cylinder: peak prechamber pressure [bar] (6)
float64[] fuel_mg               # per cylinder: fuel injected in this cycle [mg] (6)
