# A flow through a restriction over a block: increments over each degree (K samples).
# Sign: intake = manifold -> main chamber, exhaust = main chamber -> manifold, throat = prechamber -> main.
float64[] mass_kg               # species masses carried [kg], K x 4 row-major (O2, N2, CO2, H2O)
float64[] enthalpy_j            # absolute enthalpy carried [J] (upstream state)
float64[] entropy_j_per_k       # absolute entropy carried [J/K] (upstream state)
