# Engine-brake shaft over a block at 1 degCA (Eq. 5). Published by the dyno node, which owns /clock.
BlockHeader header              # block identity: index, crank window, sim time
float64[] crank_angle_deg       # engine crank angle theta [degCA], never wrapped
float64[] time_s                # simulation time [s]
float64[] speed_rad_s           # shaft angular speed [rad/s]
float64[] engine_torque_nm      # sum over cylinders of gas + inertia torque as the shaft applied it [N m] (docs/components.md, block coupling)
float64[] friction_torque_nm    # sum over cylinders of friction torque as the shaft applied it [N m]
