"""``python -m graspbo``: the command-line interface."""

from graspbo.cli import main

main()
