"""The ``granmf`` command line.

Each subcommand lives in its own module ``granmf.cli._<name>`` exposing
``add_parser(subparsers)`` (which registers its options) and ``run(args) -> int``; the module
is imported only when its command is run, so ``granmf table2`` never imports JAX.

Bad input (a :class:`granmf.ParameterError`, or any other ``ValueError``, such as a result
that is not finite and so cannot be written as JSON) prints one line on stderr and exits with
status 2, without a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from .._compile_cache import prefer_cacheable_programs

#: command name -> (module, one-line help)
COMMANDS = {
    "table2": ("_table2", "T_tr/T_rot of models A-E against the paper's Table 2"),
    "fluxbalance": ("_fluxbalance", "cold-zone temperature T_y(A omega) of the flux balance"),
    "table1": ("_table1", "vibrated-cell DSMC of Table 1's runs and the flux-balance check"),
    "dsmc": ("_dsmc", "DSMC of the homogeneous rough gas: steady T_tr/T_rot, rates, a2"),
    "ode": ("_ode", "integrate Eq. (1): T_tr(t), T_rot(t) of a driven or cooling gas"),
    "anisotropic": ("_anisotropic", "T_y/T_x, T_tr/T_rot of the three-temperature cold zone"),
    "edmd": ("_edmd", "exact event-driven MD of the vibrated cell with its real N disks"),
    "estimate": ("_estimate", "r, beta0, mu, alpha and cold-zone temperatures from tracks"),
}


class _Parser(argparse.ArgumentParser):
    """argparse that reports usage errors in one line with exit status 2."""

    def error(self, message):
        self.exit(2, f"granmf: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="granmf", description=__doc__.splitlines()[0])
    from .. import __version__

    parser.add_argument("--version", action="version", version=f"granmf {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name, (module, help_) in COMMANDS.items():
        p = sub.add_parser(name, help=help_, description=help_)
        importlib.import_module(f".{module}", __name__).add_parser(p)
    return parser


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    # Build only the parser of the requested command: other commands' modules stay unimported.
    parser = _Parser(prog="granmf", description=__doc__.splitlines()[0])
    if argv and argv[0] in COMMANDS:
        sub = parser.add_subparsers(dest="command", parser_class=_Parser)
        module, help_ = COMMANDS[argv[0]]
        mod = importlib.import_module(f".{module}", __name__)
        mod.add_parser(sub.add_parser(argv[0], help=help_, description=help_))
        args = parser.parse_args(argv)
        prefer_cacheable_programs()  # before JAX/equinox: repeated runs skip XLA compiles
        try:
            status = int(mod.run(args) or 0)
            sys.stdout.flush()  # a closed pipe surfaces here, inside the handlers below
            return status
        except ValueError as exc:  # ParameterError, or a value no computation can take
            print(f"granmf {argv[0]}: error: {exc}", file=sys.stderr)
            return 2
        except KeyboardInterrupt:
            print(f"granmf {argv[0]}: interrupted", file=sys.stderr)
            return 130
        except BrokenPipeError:  # e.g. `granmf table2 | head -1`: quiet, like other tools
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            return 141
    build_parser().parse_args(argv)  # prints help/version or a usage error
    return 2
