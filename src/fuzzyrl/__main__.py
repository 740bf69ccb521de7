"""``python -m fuzzyrl`` is the ``fuzzyrl`` command."""

import sys

from fuzzyrl.cli import main

if __name__ == "__main__":  # not when a worker process started by spawn imports this module
    sys.exit(main())
