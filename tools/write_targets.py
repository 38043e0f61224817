"""Write the built-in yachts' target tables into src/layline/data/targets/ (after a physics change).

Usage: python tools/write_targets.py [YACHT ...]
"""

import sys
import warnings

from layline.targets import write_shipped

if __name__ == "__main__":
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for path in write_shipped(sys.argv[1:] or None):
            print(path)
