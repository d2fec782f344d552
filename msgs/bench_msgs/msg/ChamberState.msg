# One chamber (main chamber or prechamber) of a cylinder over a block: K samples each.
# States are values at the end of each degree; *_j / *_kg increments are integrals over that degree.
# Species arrays are K x 4 row-major, species order O2, N2, CO2, H2O.
float64[] p_pa                  # gas pressure [Pa]
float64[] t_k                   # gas temperature [K]
float64[] v_m3                  # volume [m^3]
float64[] mass_kg               # species masses [kg], K x 4
float64[] fuel_liquid_kg        # injected/arrived fuel not yet prepared [kg]
float64[] fuel_prepared_kg      # prepared fuel not yet burned [kg]
float64[] heat_j                # heat to the walls over the degree [J], positive when the gas loses heat
float64[] heat_over_t_j_per_k   # integral of dQ/T_gas over the degree [J/K]
float64[] fuel_burned_kg        # fuel burned over the degree [kg]
