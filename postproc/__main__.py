import sys

from .cli import main
from .errors import install_warning_format

install_warning_format()        # logs name no path of this machine
sys.exit(main())
