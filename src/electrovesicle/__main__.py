"""``python -m electrovesicle``."""

from .cli import main

raise SystemExit(main())
