"""What a user writes: the strict YAML reader, dotted keys, the vehicle and case records."""
