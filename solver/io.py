"""The one reader and writer of the package's files: atomic netCDF and CSV, provenance.

Every output is written to a temporary file in the target folder and renamed into place, so an
interrupted run never leaves a truncated file under the final name. Files get the permissions
of an ordinary ``open()`` under the process's umask (0644 under the usual 022), not
``mkstemp``'s 0600, so collaborators on shared storage can read them.
"""

from __future__ import annotations

import csv
import os
import subprocess
import tempfile
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np
import xarray as xr

ENGINE = "netcdf4"


def _encoding(ds: xr.Dataset) -> dict:
    """zlib for numeric arrays; no ``_FillValue`` on coordinates (CF 2.5.1: a coordinate
    variable has no missing values)."""
    enc = {}
    for name, var in ds.variables.items():
        e = {}
        if var.dtype.kind in "fiu" and var.ndim > 0:
            e.update(zlib=True, complevel=4)
        if name in ds.coords and var.dtype.kind in "fiuc":
            e["_FillValue"] = None
        if e:
            enc[name] = e
    return enc


def _with_history(ds: xr.Dataset) -> xr.Dataset:
    """A copy of ``ds`` whose CF ``history`` attribute gains a line: when and by what it was written."""
    import datetime
    import sys

    from . import __version__
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    prog = " ".join(Path(a).name if k == 0 else a for k, a in enumerate(sys.argv)) or "python"
    line = f"{stamp}: written by dambreak-sph {__version__} ({prog})"
    old = str(ds.attrs.get("history", "")).strip()
    out = ds.copy(deep=False)
    out.attrs = dict(ds.attrs, history=f"{old}\n{line}" if old else line)
    return out


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _temporary(path: Path) -> str:
    """A new empty temporary file next to ``path`` with umask-honouring permissions."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    os.chmod(tmp, 0o666 & ~_umask())
    return tmp


def _commit(tmp: str, path: Path, write) -> Path:
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def write_dataset(ds: xr.Dataset, path) -> Path:
    """Write ``ds`` to ``path`` (netCDF4, zlib) atomically: a temporary file in the same folder,
    then rename. An interrupted write leaves at most a ``.tmp`` file, never a truncated file at
    ``path``."""
    path = Path(path)
    tmp = _temporary(path)
    # netCDF4 re-creates the file: write into the temporary name, keep its mode
    mode = os.stat(tmp).st_mode & 0o777

    ds = _with_history(ds)

    def write(name):
        ds.to_netcdf(name, engine=ENGINE, encoding=_encoding(ds))
        os.chmod(name, mode)

    return _commit(tmp, path, write)


def write_csv(path, header: Sequence[str], rows: Iterable[Sequence[str]]) -> Path:
    """Write a CSV file (``header`` then ``rows`` of already formatted cells) atomically."""
    path = Path(path)
    tmp = _temporary(path)

    def write(name):
        with open(name, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(list(header))
            for row in rows:
                w.writerow(list(row))

    return _commit(tmp, path, write)


def write_text(path, text: str) -> Path:
    """Write a text file (e.g. results/answer.md) atomically."""
    path = Path(path)
    tmp = _temporary(path)

    def write(name):
        with open(name, "w") as fh:
            fh.write(text)

    return _commit(tmp, path, write)


def open_dataset(path, variables: Sequence[str] | None = None) -> xr.Dataset:
    """Open a run, filtered, metrics or study file into memory (file closed afterwards).

    With ``variables``, only those data variables (and every coordinate and attribute) are read.
    ``time`` stays float seconds since the release (its CF units carry a reference epoch, which
    plain ``xr.open_dataset`` would decode into dates).
    """
    with xr.open_dataset(path, engine=ENGINE, decode_times=False) as ds:  # time: float seconds
        return (ds[list(variables)] if variables is not None else ds).load()


def git_commit() -> str:
    """Commit of the source tree the package was imported from ('unknown' outside git)."""
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True,
                             text=True, timeout=5)
        if out.returncode == 0:
            dirty = subprocess.run(["git", "-C", str(here), "status", "--porcelain", "--", "."],
                                   capture_output=True, text=True, timeout=5).stdout.strip()
            return out.stdout.strip() + ("-dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        pass
    return "unknown"


def versions() -> str:
    """Versions of the packages that produced a file, as 'name=version; ...'."""
    import netCDF4
    import numba

    from . import __version__
    pkgs = {"dambreak-sph": __version__, "numba": numba.__version__, "numpy": np.__version__,
            "xarray": xr.__version__, "netCDF4": netCDF4.__version__}
    return "; ".join(f"{k}={v}" for k, v in pkgs.items())
