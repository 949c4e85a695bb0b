"""Reading scenario files: what YAML allows that is worth having, and what no scenario is."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from cosim.errors import InputError
from cosim.yaml_input import MAX_FILE_BYTES, read_yaml


def test_merge_keys_fill_a_mapping_and_its_own_keys_win(tmp_path: Path) -> None:
    path = tmp_path / "merge.yaml"
    path.write_text("defaults: &d {cruise_speed_mps: 3.0, depart_s: 5}\n"
                    "cc0:\n  <<: *d\n  depart_s: 9\n")
    data, _ = read_yaml(path)
    assert data["cc0"] == {"cruise_speed_mps": 3.0, "depart_s": 9}


@pytest.mark.parametrize("kind", ["fifo", "directory", "device"])
def test_only_a_regular_file_is_read(tmp_path: Path, kind: str) -> None:
    """A FIFO with no writer would block for ever, /dev/zero never ends."""
    path = tmp_path / "scenario.yaml"
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "directory":
        path.mkdir()
    else:
        path = Path("/dev/zero")
    with pytest.raises(InputError, match="not a regular file"):
        read_yaml(path)


def test_a_file_over_the_size_limit_is_refused_unread(tmp_path: Path) -> None:
    path = tmp_path / "big.yaml"
    with path.open("wb") as stream:
        stream.truncate(MAX_FILE_BYTES + 1)  # sparse: nothing to parse in the time
    with pytest.raises(InputError, match="larger than the 10 MB"):
        read_yaml(path)
