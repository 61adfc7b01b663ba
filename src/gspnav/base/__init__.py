"""Foundations every layer uses: argument checks, read-only results, units, files, tables, the command-line frame."""
