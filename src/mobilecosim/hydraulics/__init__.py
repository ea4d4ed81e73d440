"""hydraulics domain."""
