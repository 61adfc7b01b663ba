"""Regeneration of every committed artefact (emitted code, flights); imports base and model only."""
