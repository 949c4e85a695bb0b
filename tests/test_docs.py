"""The README's scenario reference is the one generated from the schema."""

from cosim.scenario import Scenario
from cosim.schema_doc import embed, scenario_reference_markdown
from tests.conftest import ROOT


def test_readme_scenario_reference_is_current() -> None:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert embed(readme) == readme, "run `make docs` to regenerate the README reference"


def test_reference_documents_every_field() -> None:
    text = scenario_reference_markdown()
    for name in Scenario.model_fields:
        assert f"| `{name}` |" in text
    assert "| `k_xy` |" in text
    assert "| `wheel_radius_true_m` |" in text
