"""Where results go: folder names that are data-safe slugs, writability checked before any work, files
moved into place atomically, and a folder that changed under a run never overwritten.

The contract (docs/input-contract.md): a scenario's name is data, never a path — default folders are
`runs/<slug>` with a bounded slug, and their resolved path must lie inside `runs/`. Every output is
first written under a temporary name in the folder it will live in, then renamed into place; a target
that appeared meanwhile is left alone (the results go to a fresh sibling instead, and the user is told).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

from simplan.errors import UserError
from simplan.limits import check_path, short

RUNS_ROOT = Path("runs")
SLUG_MAX = 80  # characters of a default folder name (file systems allow 255 bytes; paths stay readable)
_UNSAFE = re.compile(r"[^A-Za-z0-9._+-]+")


def slug(text: str, limit: int = SLUG_MAX) -> str:
    """A file-name-safe, bounded version of `text`: no separators, no leading dots, never empty."""
    s = _UNSAFE.sub("_", str(text)[: 4 * limit]).strip("._-")[:limit].rstrip("._-")
    return s or "run"


def check_writable(path: Path, what: str) -> None:
    """Refuse, before any work, an output whose folder cannot be created or written (a real probe:
    permission bits say nothing for root, read-only mounts or pseudo file systems)."""
    path = check_path(path, what)
    parent = path.parent
    while not parent.exists():
        if parent == parent.parent:
            break
        parent = parent.parent
    if not parent.is_dir():
        raise UserError(f"{what} {short(path)}: {short(parent)} is not a folder")
    try:
        fd, probe = tempfile.mkstemp(prefix=".simplan-probe-", dir=parent)
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise UserError(f"{what} {short(path)}: cannot write in {short(parent)} ({e.strerror})") from None


def _holds_files(path: Path) -> bool:
    return path.exists() and (not path.is_dir() or any(path.iterdir()))


def fresh_out_dir(requested: str | None, default_name: str, root: Path = RUNS_ROOT) -> Path:
    """An output folder that holds no earlier results, checked writable now.

    An explicit --out that already holds results is refused (never overwrite a user's data); the default
    folder `root/<slug of default_name>` gets a fresh numbered sibling instead.
    """
    if requested is not None:
        if not requested.strip():
            raise UserError("--out: empty folder name")
        out = check_path(requested, "--out")
        if out.is_symlink():  # rename(2) replaces no link: results went to a sibling, "changed during the run"
            target = Path(os.path.realpath(out))
            if not target.is_dir():
                raise UserError(f"--out {short(out)} is a symbolic link to {short(target)}, which is not a folder")
            out = target  # the folder the link names
        if _holds_files(out):
            raise UserError(f"output folder {short(out)} already holds files; refusing to overwrite (pick another)")
        check_writable(out / "report.json", "--out")
        return out
    base = root / slug(default_name)
    if not base.resolve().is_relative_to(root.resolve()):
        raise UserError(f"output folder {short(base)} resolves outside {root}/; refusing")
    out, k = base, 1
    while _holds_files(out):
        k += 1
        out = base.with_name(f"{base.name}-{k}")
    check_writable(out / "report.json", "output folder")
    return out


def _umask() -> int:
    mask = os.umask(0o022)  # reading the umask means setting it: put it straight back
    os.umask(mask)
    return mask


def _as_if_created(path: Path, mode: int) -> None:
    """mkdtemp/mkstemp make private (0700/0600) entries; give the published one the mode an ordinary
    mkdir/open would have under the user's umask (0755/0644 at umask 022)."""
    os.chmod(path, mode & ~_umask())


def _free_sibling(path: Path) -> Path:
    k = 2
    while os.path.lexists(path.with_name(f"{path.name}-{k}")):
        k += 1
    return path.with_name(f"{path.name}-{k}")


def publish_dir(out_dir: Path, write: Callable[[Path], None]) -> Path:
    """Run `write(tmp)` into a temporary folder beside `out_dir`, then rename it to `out_dir`.

    rename(2) replaces only an absent or empty folder: one that gained files during the run (another
    writer) is left untouched, and the results land in a fresh sibling, said on stderr. Returns where.
    """
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name[:40]}.tmp-", dir=out_dir.parent))
    try:
        _as_if_created(tmp, 0o777)
        write(tmp)
        target = out_dir
        for _ in range(100):
            try:
                os.rename(tmp, target)
                break
            except OSError:  # not empty, or a file, or appeared meanwhile: never overwrite it
                target = _free_sibling(out_dir)
        else:
            raise UserError(f"cannot place results beside {short(out_dir)}; they are in {short(tmp)}")
    except BaseException:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
        raise
    if target != out_dir:
        print(f"simplan: {short(out_dir)} changed during the run; results written to {target}", file=sys.stderr)
    return target


def temp_path(final: Path) -> Path:
    """A fresh temporary name in `final`'s folder with the same suffix (encoders look at it)."""
    fd, name = tempfile.mkstemp(prefix=f".{final.stem[:40]}.tmp-", suffix=final.suffix, dir=final.parent)
    os.close(fd)
    _as_if_created(Path(name), 0o666)
    return Path(name)


def publish_file(tmp: Path, final: Path) -> Path:
    """Move a finished temporary file to `final` without ever replacing a file there (link + unlink:
    link(2) fails if the name exists). A name taken meanwhile → a fresh sibling, said on stderr."""
    target = final
    for _ in range(100):
        try:
            os.link(tmp, target)
            break
        except FileExistsError:
            target = final.with_name(f"{final.stem}-{_ + 2}{final.suffix}")
        except OSError:  # no hard links on this file system: rename, checked just before
            if os.path.lexists(target):
                target = final.with_name(f"{final.stem}-{_ + 2}{final.suffix}")
                continue
            os.rename(tmp, target)
            break
    else:
        raise UserError(f"cannot place {short(final)}; the result is in {short(tmp)}")
    if tmp.exists():
        os.unlink(tmp)
    if target != final:
        print(f"simplan: {short(final)} appeared during the run; wrote {target}", file=sys.stderr)
    return target


class StagedFile:
    """An output file written under a temporary name beside its final one, then published.

    `with StagedFile(path) as f: write(f.tmp); where = f.publish()` — on an error (or Ctrl-C) before
    publish() the temporary file is removed and nothing appears under the final name.
    """

    def __init__(self, final: Path):
        self.final = Path(final)
        self.tmp: Path | None = None
        self.published: Path | None = None

    def __enter__(self) -> StagedFile:
        self.final.parent.mkdir(parents=True, exist_ok=True)
        self.tmp = temp_path(self.final)
        return self

    def publish(self) -> Path:
        self.published = publish_file(self.tmp, self.final)
        return self.published

    def __exit__(self, *exc) -> None:
        if self.published is None and self.tmp is not None and self.tmp.exists():
            self.tmp.unlink()


def check_new_file(path: str, what: str, suffixes: tuple[str, ...]) -> Path:
    """An output file name the user gave: right suffix, not there yet (never overwritten), writable."""
    out = check_path(path, what)
    if out.suffix.lower() not in suffixes:
        raise UserError(f"{what} {short(out)}: use a {' or '.join(suffixes)} file name")
    if os.path.lexists(out):
        raise UserError(f"{short(out)} exists; refusing to overwrite it (choose another name or delete it)")
    if not out.parent.is_dir():  # a file name with a typo in its folder is not a request to create one
        raise UserError(f"{what} {short(out)}: folder {short(out.parent)} does not exist")
    check_writable(out, what)
    return out


def check_outside(path: str | Path | None, folder: Path, what: str) -> None:
    """A file the user asked for (--plot, --video) may not lie in the run folder: simplan writes that folder
    whole (run.png, report.json, …), and a file put there first either collides with one of them or sends
    the results to a sibling folder."""
    if path is None:
        return
    inside = Path(path).absolute().parent
    if inside == folder.absolute() or folder.absolute() in inside.parents:
        raise UserError(
            f"{what} {short(path)}: inside the run folder {short(folder)}, which simplan writes whole; "
            "name a file outside it"
        )


def emit_row(row: dict, jsonl: str | Path | None = None) -> None:
    """Print one result row as a JSON line and, given `jsonl`, append the same line to that file (how
    the measurement scripts keep rows of a run that may be interrupted)."""
    line = json.dumps(row)
    print(line, flush=True)
    if jsonl is not None:
        with open(jsonl, "a") as out:
            out.write(line + "\n")
