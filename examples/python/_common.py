"""What the example scripts share: the command line (--server, --token, --out), the package
found in the checkout when it is not installed, and the examples folder."""

import argparse
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
EXAMPLES = os.path.dirname(HERE)

try:
    import springtune  # noqa: F401
except ImportError:  # run from the checkout without installing: use client/python
    sys.path.insert(0, os.path.join(os.path.dirname(EXAMPLES), "client", "python"))
    import springtune  # noqa: F401


def task_file(name: str) -> str:
    """The path of an example task (examples/NAME)."""
    return os.path.join(EXAMPLES, name)


def arguments(description: str, driver: bool = False) -> argparse.Namespace:
    """Parses the common options; ``driver`` adds --driver and --cycles."""
    p = argparse.ArgumentParser(description=description)
    p.add_argument("--server", default=os.environ.get("SPRINGTUNE_SERVER",
                                                      "http://127.0.0.1:8080"),
                   help="the daemon (default $SPRINGTUNE_SERVER or http://127.0.0.1:8080)")
    p.add_argument("--token", default=None, help="bearer token (default $SPRINGTUNE_TOKEN)")
    p.add_argument("--out", default=".", help="folder for the PNG figures (default .)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    if driver:
        p.add_argument("--driver", default="arm-1", help="the arm to run on (default arm-1)")
        p.add_argument("--cycles", type=int, default=3, help="periods per run (default 3)")
    args = p.parse_args()
    os.makedirs(args.out, exist_ok=True)
    import matplotlib
    matplotlib.use("Agg")
    return args


def fmt(x: object) -> str:
    """A number in 4 significant digits, "rigid" for None."""
    return "rigid" if x is None else f"{x:.4g}" if isinstance(x, (int, float)) else str(x)
