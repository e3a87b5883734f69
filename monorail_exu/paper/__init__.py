"""The wheel out-of-round study reproduced: figures, tables and results/paper/."""
