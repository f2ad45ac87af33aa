"""The progress :meth:`Client.wait` shows on a terminal: a tqdm bar when tqdm is installed,
else one line rewritten in place, with the solver's harmonics, iteration and objective."""

import sys
from typing import Any, Dict, Optional


class ProgressDisplay:
    """Shows a job's events on stderr; :meth:`close` ends the line."""

    def __init__(self, job_id: str) -> None:
        self.job_id = job_id
        self._bar: Optional[Any] = None
        self._line = False
        try:
            from tqdm import tqdm  # type: ignore[import]
        except ImportError:
            tqdm = None
        if tqdm is not None:
            self._bar = tqdm(desc=f"job {job_id}", unit="it", file=sys.stderr, leave=True)

    def update(self, event: str, data: Dict[str, Any]) -> None:
        """Takes one event of the job's stream."""
        if event == "progress":
            text = (f"h={data.get('harmonics')} it={data.get('iteration')} "
                    f"J={_g(data.get('objective'))} viol={_g(data.get('infeasibility'))}")
        elif event == "state":
            text = str(data.get("status", ""))
        else:
            return
        if self._bar is not None:
            if event == "progress":
                self._bar.update(1)
            self._bar.set_postfix_str(text, refresh=True)
        else:
            sys.stderr.write(f"\rjob {self.job_id}: {text}\033[K")
            sys.stderr.flush()
            self._line = True

    def close(self) -> None:
        """Ends the display."""
        if self._bar is not None:
            self._bar.close()
        elif self._line:
            sys.stderr.write("\n")
            sys.stderr.flush()


def _g(x: Any) -> str:
    return f"{x:.6g}" if isinstance(x, (int, float)) else "-"
