"""Grids of speed-up runs on local processes or Ray, the SQLite database and its exports."""
