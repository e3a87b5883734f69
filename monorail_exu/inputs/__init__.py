"""What the vehicle runs over: track irregularity, beam features, wheel out-of-round, the tabulated tyre inputs."""
