"""Lab data for the virtual bench, without ROS: read measurements (CSV, ASAM MDF4, rosbag2 MCAP bags), map
their channels onto the bench's channels with unit conversion (pint), align and score a bench run against
a measurement (``compare``), analyse measured pressure traces (``pressure``), export bags (``export``).

Channel names on the bench side are the DAQ channels of ``sim_core.measures.daq_channels``: time channels
(``speed_rpm``, ``brake_torque_nm``, ...) and crank-angle channels ``cyl<i>_main_p`` / ``cyl<i>_pre_p``.
docs/labdata.md is the walk-through.
"""
