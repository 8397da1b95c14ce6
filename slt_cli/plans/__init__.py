"""Numerical plans A–I: definitions (which runs), executors (how they run), results (tables)."""
