"""``python -m feeler``: the ``feeler`` command (what ``feeler results`` runs each record with)."""

import sys

from feeler.cli import main

if __name__ == "__main__":
    sys.exit(main())
