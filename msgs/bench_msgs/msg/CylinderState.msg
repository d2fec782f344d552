# State of one cylinder (main chamber + prechamber) over a block at 1 degCA. Published by cylinder_<i>.
BlockHeader header              # block identity: index, crank window, sim time
uint8 cylinder                  # 1..6
float64[] crank_angle_deg       # cylinder angle phi in [0, 720), 0 = BDC before compression, 180 = firing TDC
int32[] cycle                   # cylinder cycle index of each sample
ChamberState main               # main chamber
ChamberState pre                # prechamber (constant volume)
float64[] work_j                # integral of p dV of the main chamber over the degree [J]
float64[] fuel_injected_kg      # fuel injected into the prechamber over the degree [kg]
Flow intake                     # inlet valve, intake manifold -> main chamber
Flow exhaust                    # exhaust valve, main chamber -> exhaust manifold
Flow throat                     # throat holes, prechamber -> main chamber
float64[] gas_torque_nm         # gas-pressure torque, mean over the degree [N m]
float64[] inertia_torque_nm     # reciprocating inertia torque, mean over the degree [N m]
float64[] friction_torque_nm    # friction torque (Rezeka-Henein), mean over the degree [N m], positive = resisting
float64[] fuel_unburned_exhausted_kg  # fuel unburned at EVO (both chambers), leaving with the exhaust [kg]
