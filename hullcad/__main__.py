"""``python -m hullcad``: the command line."""

from hullcad.cli import main

main()
