"""The whole system end to end: ``./transport run`` (start the nodes, watch,
stop), the run's metrics and its plots."""
