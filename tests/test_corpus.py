"""The malformed-input corpus: every file in tests/corpus is refused in one line, exit 2.

Each file says on its first line what the message must contain (`# expect: ...`); the
message must also name the file, and the field or line when there is one.
"""

import re
from pathlib import Path

import pytest

from cosim.cli import EXIT_BAD_INPUT, main

CORPUS = Path(__file__).resolve().parent / "corpus"
CASES = sorted(CORPUS.glob("*.yaml"))


def test_the_corpus_is_large() -> None:
    assert len(CASES) >= 40


@pytest.mark.parametrize("path", CASES, ids=[p.stem for p in CASES])
def test_a_malformed_input_is_refused_in_one_line(path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    first = path.read_text(encoding="utf-8").splitlines()[0]
    assert first.startswith("# expect: "), "each corpus file says what it expects"
    expected = first.removeprefix("# expect: ")
    code = main(["validate", str(path)])
    out, err = capsys.readouterr()
    assert code == EXIT_BAD_INPUT, out + err
    assert out == ""
    assert err.count("\n") == 1, err
    assert err.startswith("error: ") and "Traceback" not in err
    assert expected in err, err
    assert path.name in err or "data/" in err, err
    # other fields at fault are named, never counted; no class name of the schema leaks
    assert "more]" not in err, err
    assert not re.search(r"\b[A-Z][a-z]+(?:[A-Z][a-z]+)+(?:Spec|Trigger|Model)\b", err), err
