# Pressure analysis of one measured cycle of one cylinder (node pressure_analyser, bench_labdata.heat_release;
# the assumptions are in docs/labdata.md). Angles are degrees after that cylinder's firing TDC; the % terms
# are of the chemical availability of the fuel burned in the cycle.
builtin_interfaces/Time stamp   # sim time of the DAQ block that completed the cycle
uint8 cylinder                  # cylinder number 1..6
string channel                  # the analysed main-chamber pressure channel, e.g. cyl1_main_p
int32 cycle                     # that cylinder's cycle index
bool prechamber_pressure        # the prechamber's measured pressure was used (else the main's stands for both)
float64 speed_rpm               # engine speed the analysis used [rpm]
float64 trapped_mass_mg         # trapped mass at IVC [mg]
string trapped_mass_method      # gas_exchange (the port pressures), air_flow, or given
float64 pmax_bar                # peak pressure [bar]
float64 pmax_angle_deg          # its angle [degCA]
float64 imep_bar                # net indicated mean effective pressure [bar]
float64 mfb10_deg               # 10 % of the fuel burned [degCA]
float64 mfb50_deg               # 50 % of the fuel burned [degCA]
float64 mfb90_deg               # 90 % of the fuel burned [degCA]
float64 burned_fuel_mg          # fuel burned, first law of the closed charge IVC..EVO [mg]
float64 heat_release_j          # its heat release, LHV x burned fuel [J]
float64 wall_heat_j             # wall heat IVC..EVO (Annand) [J]
float64 closed_work_j           # work of the closed part IVC..EVO [J]
float64 t_max_k                 # peak mean gas temperature [K]
float64 t_max_angle_deg         # its angle [degCA]
float64 work_pct                # work [% of burned fuel availability]
float64 heat_loss_availability_pct          # availability of the wall heat [%]
float64 charge_availability_ivc_pct         # charge availability at IVC [%]
float64 charge_availability_evo_pct         # charge availability at EVO [%]
float64 irreversibility_pct                 # total irreversibility by balance [%]
float64 combustion_irreversibility_estimate_pct   # combustion irreversibility, docs/second_law.md §8 [%]
