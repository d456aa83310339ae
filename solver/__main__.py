"""``python -m solver``: the solver commands of the tsb CLI without the web stack."""

from .cli import main

raise SystemExit(main())
