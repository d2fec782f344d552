# Identifies one block of K samples at 1 degCA: engine crank degrees (start_deg, start_deg + n_deg].
# Samples inside the block are taken at the end of each degree.
builtin_interfaces/Time stamp   # simulation time at the end of the block (sim clock, deterministic)
uint64 block_index              # k, counted from 0 at the start of the run
int64 start_deg                 # engine crank angle at the start of the block [degCA], never wrapped
uint32 n_deg                    # K, the block length [degCA]
