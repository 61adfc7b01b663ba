"""Foundations every layer uses: checks, read-only results, units, files, tables, the CLI, the parallel map."""
