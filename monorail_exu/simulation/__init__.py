"""One case run in the time domain: simulate, compute metrics, write the results folder."""
