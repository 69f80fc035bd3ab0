"""The problem-file fuzzer (tests/fuzz.py), seeded and bounded to about a minute: every mutated
shipped problem gets exit 0, 1 or 2, one-line errors naming the file, check-ok files plan without
a bad-input or internal error, and every success re-verifies and passes an independent numpy check.
At scale: ``python -m tests.fuzz --files 10000``."""

from __future__ import annotations

from .fuzz import fuzz


def test_mutated_problem_files_keep_every_promise(tmp_path):
    tally = fuzz(tmp_path, seed=2026, seconds=50)
    assert tally.files >= 100, tally.line()  # it ran for real
    assert tally.plan[0] >= 5, tally.line()  # and some mutants still plan (and were checked)
    assert not tally.violations, tally.line() + "\n" + "\n".join(tally.violations[:20])
