"""Subcommands of the segstereo console command (see segstereo.cli)."""
