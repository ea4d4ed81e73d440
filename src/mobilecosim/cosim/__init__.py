"""cosim domain."""
