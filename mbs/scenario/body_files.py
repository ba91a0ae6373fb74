"""Flexible-body files of a scenario: found next to the scenario, or made once into a cache.

A body entry may say how its file is made (``make = ["reduce", "rail", ...]``, the arguments of
``pipeline.py``). When the file is missing, the command runs in a separate process (so that the
multibody program itself never imports the FE or reduction code) and the result is kept in the
cache folder under a name that hashes the arguments: ``--cache DIR``, else ``$MBS_BODY_CACHE``,
else ``~/.cache/cadfem-mbs/bodies``.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path

from cadfem.errors import InputError
from mbs.cache import cache_dir, making

_RUN_PIPELINE = "import sys, pipeline; sys.exit(pipeline.main(sys.argv[1:]))"


def default_cache_dir() -> Path:
    """``$MBS_BODY_CACHE``, else ``~/.cache/cadfem-mbs/bodies`` (:func:`mbs.cache.cache_dir`)."""
    return cache_dir("MBS_BODY_CACHE", "bodies")


def cached_name(file: str, make: Sequence[str]) -> str:
    """File name of a made body in the cache: ``<stem>-<hash of the arguments>.fbody.h5``."""
    key = hashlib.sha256(json.dumps(list(make)).encode()).hexdigest()[:12]
    stem = Path(file).name
    for suffix in (".h5", ".fbody"):
        stem = stem.removesuffix(suffix)
    return f"{stem}-{key}.fbody.h5"


def resolve_body_file(file: str, make: Sequence[str] | None, base_dir: Path, cache_dir: Path | None,
                      where: str) -> Path:
    """The path of a body file; makes it (once) when missing and ``make`` is given."""
    p = Path(file)
    if not p.is_absolute():
        p = base_dir / p
    if p.is_file():
        return p
    if not make:
        raise InputError(f"{where} file: {p} does not exist (make it with `python pipeline.py reduce ...`)")
    cache = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    target = cache / cached_name(file, make)
    if target.is_file():
        return target
    cache.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=cache, prefix=".make-") as tmp, making(where, make):
        cmd = [sys.executable, "-c", _RUN_PIPELINE, *[str(a) for a in make], "--out", tmp]
        proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
        made = sorted(Path(tmp).glob("*.fbody.h5"))
        if proc.returncode != 0 or len(made) != 1:
            tail = (proc.stderr or proc.stdout).strip().splitlines()[-3:]
            raise InputError(f"{where} make: `pipeline.py {' '.join(make)}` failed (status {proc.returncode}): "
                             f"{' / '.join(tail)}")
        os.replace(made[0], target)
    return target
