"""The command line's commands, one module per kind of input (registered on one typer app)."""
