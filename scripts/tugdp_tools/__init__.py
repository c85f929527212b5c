"""Subcommands of scripts/tugdp that run inside the project environment."""
