"""Progress of a running sweep on stderr: a tqdm bar when tqdm is installed, else one plain
line per finished case (``[3/9] case 2 ok 1.23 s``). Used by the CLI layer only."""

from __future__ import annotations

import sys
from typing import TextIO

from mbs.sweep.run import CaseResult


class Progress:
    """Callable ``(result, n_done, n_total)`` for ``run_sweep(on_done=...)``; ``close()``
    ends the bar. ``use_tqdm=None`` picks tqdm when it imports."""

    def __init__(self, total: int, *, stream: TextIO | None = None, use_tqdm: bool | None = None) -> None:
        self.total = total
        self.stream = stream or sys.stderr
        self._bar = None
        self.failed = 0
        if use_tqdm is not False:
            try:
                from tqdm import tqdm
            except ImportError:
                tqdm = None
            if tqdm is not None:
                tqdm.monitor_interval = 0  # no monitor thread: worker processes may be forked later
                self._bar = tqdm(total=total, file=self.stream, unit="case", desc="sweep")

    def __call__(self, res: CaseResult, done: int, total: int) -> None:
        self.failed += not res.ok
        if self._bar is not None:
            self._bar.update(1)
            self._bar.set_postfix(failed=self.failed, refresh=False)
            return
        note = "ok" if res.ok else "FAILED"
        print(f"[{done}/{total}] case {res.index} {note} {res.wall_s:.2f} s", file=self.stream, flush=True)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
