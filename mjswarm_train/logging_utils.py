"""Run-directory logging: an appending CSV writer for SB3's logger (resume keeps history).

SB3's own CSV writer truncates its file when a run is resumed; ``AppendingCSV`` appends and
widens the header when new keys appear (rewriting the file once), so ``progress.csv`` holds
the whole history of a resumed run.
"""
from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

from stable_baselines3.common.logger import KVWriter


class AppendingCSV(KVWriter):
    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.keys: list[str] = []
        if self.path.is_file() and self.path.stat().st_size:
            with open(self.path, newline="") as f:
                self.keys = next(csv.reader(f), [])

    def write(self, key_values: dict[str, Any], key_excluded: dict[str, Any],
              step: int = 0) -> None:
        row = {k: v for k, v in key_values.items()
               if not (key_excluded.get(k) and "csv" in key_excluded[k])
               and isinstance(v, (int, float, str))}
        new = [k for k in row if k not in self.keys]
        if new:
            old_rows: list[dict[str, str]] = []
            if self.path.is_file() and self.keys:
                with open(self.path, newline="") as f:
                    old_rows = list(csv.DictReader(f))
            self.keys = sorted(set(self.keys) | set(new))
            with open(self.path, "w", newline="") as f:
                w = csv.DictWriter(f, fieldnames=self.keys)
                w.writeheader()
                w.writerows(old_rows)
        with open(self.path, "a", newline="") as f:
            csv.DictWriter(f, fieldnames=self.keys).writerow(row)

    def close(self) -> None:
        pass
