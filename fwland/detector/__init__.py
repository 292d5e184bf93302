"""The PX4 fixed-wing land detector, auto-disarm and launch detection (pure, no I/O)."""
