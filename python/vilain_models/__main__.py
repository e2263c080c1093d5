"""`python -m vilain_models`: see vilain_models.cli for the commands and exit statuses."""

import sys

from .cli import main

sys.exit(main())
