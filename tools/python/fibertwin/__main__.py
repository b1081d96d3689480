"""python -m fibertwin: the fibertwin command line, the same subcommands, flags and outputs."""
import sys

from fibertwin._core import main

sys.exit(main(["fibertwin"] + sys.argv[1:]))
