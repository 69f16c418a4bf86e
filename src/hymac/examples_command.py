"""``hymac examples [DIR]``: copy the example rigs, study files, bond graphs and scripts
shipped with hymac into ``DIR`` (default ``./examples``, so that the README's commands run
as written), to read, run and edit.

The files are the repository's ``examples/`` folder.  A wheel ships it as the package
``hymac.examples`` (``package-dir`` in ``pyproject.toml``); a source checkout reads the
folder itself.  Existing files are never overwritten without ``--force``.

Messages of hymac that point at an example name the file and this command
(``dwell-cure.toml from `hymac examples```).
"""

from __future__ import annotations

import argparse
from importlib import resources
from importlib.abc import Traversable
from pathlib import Path

from hymac import console
from hymac.errors import InputError

__all__ = ["add_arguments", "main_from_args", "examples_root", "example_files",
           "copy_examples", "DEFAULT_DIR", "SUFFIXES"]

#: Where ``hymac examples`` copies to when no DIR is given.
DEFAULT_DIR = Path("examples")
#: The kinds of file that are examples (the rest, e.g. caches, is left out): rigs, studies
#: and bond graphs, their notes and scripts, and the data files they read (``.csv``: a
#: five-bar path's ``points_file``).
SUFFIXES = (".toml", ".md", ".py", ".csv")


def examples_root() -> Traversable:
    """The folder of the bundled examples: the source checkout's ``examples/`` when hymac
    runs from one (``src/hymac`` beside ``pyproject.toml``), else the installed package
    ``hymac.examples``.

    Raises
    ------
    InputError
        If neither is present (an installation without its package data).
    """
    here = Path(__file__).resolve().parent
    checkout = here.parent.parent
    if (checkout / "pyproject.toml").is_file() and (checkout / "examples").is_dir():
        return checkout / "examples"
    try:
        return resources.files("hymac.examples")
    except ModuleNotFoundError:
        raise InputError("hymac examples", "not installed",
                         "this installation of hymac has no bundled examples; reinstall "
                         "hymac from its wheel") from None


def _walk(node: Traversable, prefix: str = ""):
    for child in sorted(node.iterdir(), key=lambda c: c.name):
        rel = f"{prefix}{child.name}"
        if child.is_dir():
            if child.name != "__pycache__" and not child.name.startswith("."):
                yield from _walk(child, rel + "/")
        elif child.name.endswith(SUFFIXES) and child.name != "__init__.py":
            yield rel, child


def example_files() -> list[str]:
    """Relative paths (``/``-separated) of every bundled example file, sorted."""
    return [rel for rel, _ in _walk(examples_root())]


def copy_examples(dest: str | Path = DEFAULT_DIR, force: bool = False) -> list[Path]:
    """Copy every bundled example into ``dest`` (created if needed), keeping the
    sub-folders (study files name their rig relative to themselves).

    Parameters
    ----------
    dest : str or Path
        Target folder.
    force : bool
        Overwrite files that exist; without it an existing file is refused before
        anything is written.

    Returns
    -------
    list of Path
        The files written.

    Raises
    ------
    InputError
        If ``dest`` is a file, or (without ``force``) an example file exists in it.
    """
    dest = Path(dest)
    if dest.exists() and not dest.is_dir():
        raise InputError("DIR", str(dest), "is a file; give a folder to copy the examples into")
    root = examples_root()
    if isinstance(root, Path) and dest.resolve() == root.resolve():
        raise InputError("DIR", str(dest), "is the bundled examples folder itself")
    files = list(_walk(root))
    if not force:
        clash = [rel for rel, _ in files if (dest / rel).exists()]
        if clash:
            raise InputError("DIR", str(dest),
                             f"already holds {clash[0]}"
                             + (f" and {len(clash) - 1} more example file(s)" if len(clash) > 1 else "")
                             + "; use --force to overwrite or choose another folder")
    written = []
    for rel, src in files:
        target = dest / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(src.read_bytes())
        written.append(target)
    return written


def add_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add the options of ``hymac examples`` to ``parser`` (and return it)."""
    parser.add_argument("dir", nargs="?", type=Path, default=DEFAULT_DIR, metavar="DIR",
                        help=f"folder to copy the examples into (default ./{DEFAULT_DIR})")
    parser.add_argument("--force", action="store_true",
                        help="overwrite example files that are already there")
    parser.add_argument("--list", action="store_true",
                        help="list the bundled examples, copy nothing")
    console.add_quiet(parser)
    return parser


def main_from_args(args: argparse.Namespace) -> int:
    """Run ``hymac examples``: 0 copied (or listed); a refusal raises
    :class:`~hymac.errors.InputError` (the CLI exits 2)."""
    if args.list:
        for rel in example_files():
            print(rel)
        return 0
    written = copy_examples(args.dir, force=args.force)
    console.progress("examples", args.quiet)(f"copied {len(written)} file(s)")
    for p in written:
        print(p)
    d = args.dir
    print(f"try: hymac analyse {d / 'dwell-cure.toml'} ; hymac sweep "
          f"{d / 'studies' / 'rr-gear-ratios.toml'}")
    return 0
