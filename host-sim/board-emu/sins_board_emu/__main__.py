import sys

from .cli import std_opts

std_opts(sys.argv[1:])  # --help, --version: before Unicorn is imported

from .emu import main  # noqa: E402

sys.exit(main())
