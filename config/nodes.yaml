# ROS parameters of the bench nodes (standard ros__parameters form; the launcher passes this file to every
# node with --params-file and adds the per-run values: snapshot, stop_after_blocks, index,
# expected_subscribers).
/**:
  ros__parameters:
    timeout_s: 0.0            # a fixed wall budget for a missing block before a fault; 0 = the stall budget below
    stall_warn_s: 2.5         # wall seconds without the next block before a /rosout warning naming the late inputs
    stall_fault_s: 60.0       # least wall seconds a block may be missing while its publisher is alive before a fault (or 500 mean block times)
    start_timeout_s: 120.0    # wall seconds to wait for every partner to appear at start
    use_sim_time: true        # every node but the clock owner follows /clock
dyno:
  ros__parameters:
    use_sim_time: false       # the dyno owns /clock
    clock_period_s: 0.005     # sim seconds between /clock messages (200 Hz; 0 = every block)
    status_period_deg: 720    # /bench/status once per engine cycle, and on every state or target change
