"""Model-generic analyses on the hybrid engine: simulation, gaits, continuation, maps, contact, speed."""
