"""Bundled examples: each module builds a system and runs its study."""
