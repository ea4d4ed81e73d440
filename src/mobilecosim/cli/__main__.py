"""`python -m mobilecosim.cli` (same as the `mobilecosim` command)."""

from mobilecosim.cli import main

main()
