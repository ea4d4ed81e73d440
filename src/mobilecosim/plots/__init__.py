"""plots domain."""
