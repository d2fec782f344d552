# One injection for one cylinder and cycle, issued by the fuel pump one block ahead of the static timing.
uint8 cylinder                  # 1..6
int32 cycle                     # cylinder cycle index
float64 start_deg               # dynamic injection timing: cylinder angle phi at needle opening [degCA]
float64 duration_deg            # injection duration [degCA]
float64 mass_kg                 # fuel mass for this injection [kg]
float64 mean_dp_pa              # mean pressure drop across the nozzle [Pa]
float64 rack_mm                 # rack position it was computed from [mm]
float64 speed_rpm               # engine speed it was computed from [rpm]
