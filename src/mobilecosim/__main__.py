"""`python -m mobilecosim` (same as the `mobilecosim` command)."""

from mobilecosim.cli import main

main()
