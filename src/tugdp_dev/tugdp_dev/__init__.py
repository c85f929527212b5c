"""The development tools of a tugdp checkout: the subcommands of scripts/tugdp that run inside
the project environment, and the helper processes they start."""
