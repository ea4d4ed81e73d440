"""control domain."""
