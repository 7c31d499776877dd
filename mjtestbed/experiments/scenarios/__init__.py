"""One module per vehicle: its Vehicle binding and its named scenarios (paper setups)."""
