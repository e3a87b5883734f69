"""Files the toolkit reads and writes: atomic staged writes, the measured-data format."""
