# Turbocharger air path over a block at 1 degCA (K samples each). Published by the turbocharger node.
BlockHeader header              # block identity: index, crank window, sim time
float64[] intake_p_pa           # intake manifold pressure (absolute) [Pa]
float64[] intake_t_k            # intake manifold temperature [K]
float64[] intake_y              # intake manifold mass fractions, K x 4 row-major (O2, N2, CO2, H2O)
float64[] exhaust_p_pa          # exhaust manifold pressure (absolute) [Pa]
float64[] exhaust_t_k           # exhaust manifold temperature [K]
float64[] exhaust_y             # exhaust manifold mass fractions, K x 4 row-major
float64[] compressor_pressure_ratio   # total-to-total [-]
float64[] compressor_mass_flow_kg_s   # [kg/s]
float64[] compressor_efficiency       # isentropic [-]
float64[] compressor_outlet_t_k       # [K]
float64[] aftercooler_outlet_t_k      # [K]
float64[] turbine_inlet_p_pa          # [Pa]
float64[] turbine_mass_flow_kg_s      # [kg/s]
float64[] turbine_efficiency          # total-to-static [-]
float64[] tc_speed_rad_s              # turbocharger shaft speed [rad/s]
float64[] air_in_kg                   # cumulative air through the compressor since the start [kg]
float64[] exhaust_out_kg              # cumulative gas through the turbine since the start [kg]
