"""Example DAQ driver distribution for the virtual bench (docs/daq.md)."""
