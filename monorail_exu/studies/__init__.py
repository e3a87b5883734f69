"""Parameter studies: study files, variants, the task cache, execution, tables and plots."""
