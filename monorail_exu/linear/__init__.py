"""The linear frequency-domain layer: modes, the frequency-response system, the linear path."""
