import sys

from .emu import main

sys.exit(main())
