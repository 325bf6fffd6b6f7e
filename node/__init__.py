"""The node runtime shared by the plant and the ECU processes: opening a bus (transport, the loopback-pinned UDP
interface), taking frames off it (rx queue), keeping a rate (absolute deadlines, overrun policies, real-time
setup), a process's life (start handshake, stop signals, harness watch), the command-line arguments every node
has, and the bare baselines (a deadline loop, a ping-pong) that the run's figures are divided by.

The network itself (the DBC, its codec, E2E, schedules, filters, bus load) is `dbc`; this package uses it.
"""
