"""python -m fixel: the command line."""
import sys

from fixel.cli import main

sys.exit(main())
