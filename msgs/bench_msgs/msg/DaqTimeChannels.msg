# Time-based measured channels (speed, torque, rack, boost, T/C speed, temperatures, air and fuel flow).
builtin_interfaces/Time stamp   # simulation time of the last sample
string driver                   # sim | replay | <real driver name>
string[] names                  # channel names, e.g. speed_rpm
string[] units                  # channel units, e.g. rpm
float64[] time_s                # sample times [s] (n_samples)
float32[] values                # n_channels x n_samples row-major (channel-major); float32: finer than any sensor, see the channel table
