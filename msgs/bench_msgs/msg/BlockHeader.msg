# Identifies one block of K samples at 1 degCA: engine crank degrees (start_deg, start_deg + n_deg].
# Samples inside the block are taken at the end of each degree. block_index 0 is the initial state: one
# sample at start_deg, n_deg = 0 (a run may continue a snapshot, so start_deg need not be 0).
builtin_interfaces/Time stamp   # simulation time at the start of the block (end of block k-1 on the shaft)
uint64 block_index              # blocks completed in this run: 0 = its initial state, b >= 1 the b-th block
int64 start_deg                 # engine crank angle at the start of the block [degCA], never wrapped
uint32 n_deg                    # K, the block length [degCA]
