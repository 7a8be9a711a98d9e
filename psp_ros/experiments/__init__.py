"""Headless matches, metrics (goals per 100 s), experiment specs and plots."""
