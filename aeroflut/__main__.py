"""``python -m aeroflut`` is the ``aeroflut`` command."""

from .cli import main

main()
