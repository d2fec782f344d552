# Crank-angle based measured channels over a block (e.g. indicated pressure per cylinder and chamber).
BlockHeader header              # block identity: index, crank window, sim time
string driver                   # driver that produced the data: sim | replay | <real driver name>
string[] names                  # channel names, e.g. cyl1_main_p
string[] units                  # channel units, e.g. bar
float64[] crank_angle_deg       # engine crank angle of each sample [degCA] (n_samples)
float32[] values                # n_channels x n_samples row-major (channel-major); float32: finer than any sensor, see the channel table
