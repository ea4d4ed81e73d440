"""driveline domain."""
