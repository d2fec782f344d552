# Hydraulic brake (Schenck, variable fill) over a block at 1 degCA: T_L = k(fill) * omega^2. Published by dyno.
BlockHeader header              # block identity: index, crank window, sim time
float64[] brake_lever           # brake lever position [0..1]
float64[] load_coefficient_nm_s2  # k_L [N m s^2]
float64[] load_torque_nm        # absorbed torque T_L [N m]
float64[] load_pct              # T_L as % of the full-load torque at the current speed [%]
float64[] brake_fill            # water fill of the rotor casing [0..1], follows the lever with dead time and lag
float64[] measured_torque_nm    # trunnion load-cell reading: load_torque_nm through the load-cell low-pass [N m]
