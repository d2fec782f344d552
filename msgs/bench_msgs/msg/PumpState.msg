# Fuel pump rack (mechanical governor, Eq. 6) over a block, and the injections issued in it. Published by fuel_pump.
BlockHeader header              # block identity: index, crank window, sim time
float64[] rack_mm               # rack position [mm]
float64[] rack_velocity_mm_s    # rack velocity [mm/s]
InjectionCommand[] commands     # injections issued in this block (for a later block)
