"""Command-line interface: a thin layer, one module per command (see :mod:`locopower.cli.main`)."""
