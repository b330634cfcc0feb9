# Cycle-level hardware model: see issue 5 / docs/HARDWARE.md.
