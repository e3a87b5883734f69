"""The command line: argument parsing, printing and exit codes live here only."""
