"""Plumbing shared by every layer: errors, atomic files and provenance, interrupts, paths.

Nothing here knows about gliders; every other layer may import it.
"""
