"""The documentation: the scenario reference page is the one generated from the schema and
documents every field; the README stays a short front page whose links resolve.

The site itself is built with `mkdocs build --strict` by `make docs` and `.ci/run`, which
fail on any warning, a broken link or anchor between the pages included.
"""

import re

import numpy as np
import pytest
from pydantic import BaseModel, TypeAdapter

from cosim.faults import FAULTS, LayoutPoles
from cosim.onboard.localisation import localisation_mode, mode_scope
from cosim.schema_doc import anchor, embed, scenario_reference_markdown, sections
from tests.conftest import ROOT
from tests.specs import cybercar

REFERENCE = ROOT / "docs" / "reference" / "scenario.md"
README = ROOT / "README.md"
README_MAX_BYTES = 20_000
LINK = re.compile(r"\]\(([^)\s]+)\)")


def _section(text: str, model_anchor: str) -> str:
    start = text.index(f'<a id="{model_anchor}"></a>')
    end = text.find('<a id="', start + 1)
    return text[start:] if end < 0 else text[start:end]


def _github_slug(heading: str) -> str:
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def _anchors(markdown: str) -> set[str]:
    headings = re.findall(r"^#{1,6} (.+)$", markdown, flags=re.MULTILINE)
    ids = re.findall(r'<a id="([^"]+)"></a>', markdown)
    return {_github_slug(h) for h in headings} | set(ids)


def test_the_reference_page_is_current() -> None:
    page = REFERENCE.read_text(encoding="utf-8")
    assert embed(page) == page, "run `make docs` to regenerate docs/reference/scenario.md"


@pytest.mark.parametrize("model", sections(), ids=lambda m: m.__name__)
def test_every_field_is_documented_in_its_section(model: type[BaseModel]) -> None:
    section = _section(scenario_reference_markdown(), anchor(model))
    assert " ".join((model.__doc__ or "").split()) in section
    assert (model.__doc__ or "").strip(), f"{model.__name__} has no docstring"
    for name in model.model_fields:
        row = re.search(rf"^\| `{name}` \|.*\| ([^|]*) \|$", section, flags=re.MULTILINE)
        assert row is not None, f"{model.__name__}.{name} is missing from the reference"
        assert row.group(1).strip(), f"{model.__name__}.{name} has no description"


def test_the_reference_reaches_the_nested_sections() -> None:
    names = {m.__name__ for m in sections()}
    assert {"Scenario", "CybercarSpec", "GuidanceSpec", "EncoderSpec", "IntegritySpec",
            "PedestrianCrossingEvent", "GpsOutageFault"} <= names
    text = scenario_reference_markdown()
    assert "| `k_xy` |" in text
    assert "| `wheel_radius_true_m` |" in text


def test_the_readme_is_a_short_front_page() -> None:
    readme = README.read_text(encoding="utf-8")
    assert len(readme.encode("utf-8")) <= README_MAX_BYTES
    assert "make demo " in readme and "make test " in readme
    assert "<!-- --8<-- [start:demo-output] -->\n```\ndemo seed " in readme, (
        "the install page includes the Quick start's sample output from these markers")
    assert "scenario-reference:begin" not in readme, "the reference lives in docs/"


def test_the_readme_links_resolve() -> None:
    readme = README.read_text(encoding="utf-8")
    links = [link for link in LINK.findall(readme) if "://" not in link]
    assert any(link.startswith("docs/") for link in links)
    for link in links:
        target, _, fragment = link.partition("#")
        path = ROOT / target if target else README
        assert path.is_file(), f"README links to {link}, which does not exist"
        if fragment and path.suffix == ".md":
            assert fragment in _anchors(path.read_text(encoding="utf-8")), (
                f"README links to {link}, which has no such heading")


def test_the_prose_names_no_commits() -> None:
    """Results are stated as they are, with the command that reproduces them; history
    (commit ids among it) belongs in the changelog."""
    commit = re.compile(r"\b(?=[0-9a-f]*[a-f])(?=[0-9a-f]*[0-9])[0-9a-f]{7,40}\b")
    pages = [README, *sorted((ROOT / "docs").rglob("*.md"))]
    for page in pages:
        if page.name == "changelog.md":
            continue
        found = commit.findall(page.read_text(encoding="utf-8"))
        assert not found, f"{page.relative_to(ROOT)} names {found}"


def test_every_page_is_in_the_site_navigation() -> None:
    nav = (ROOT / "mkdocs.yml").read_text(encoding="utf-8")
    for page in (ROOT / "docs").rglob("*.md"):
        assert str(page.relative_to(ROOT / "docs")) in nav, f"{page} is not in mkdocs.yml"


def test_the_site_pages_link_only_within_the_site() -> None:
    """Links from a page to a file outside docs/ would be broken on the built site."""
    docs = ROOT / "docs"
    for page in docs.rglob("*.md"):
        for link in LINK.findall(page.read_text(encoding="utf-8")):
            if "://" in link or link.startswith("#"):
                continue
            target = (page.parent / link.partition("#")[0]).resolve()
            assert target.is_relative_to(docs.resolve()) or (
                page.parent / link.partition("#")[0]).is_symlink(), (
                f"{page.relative_to(ROOT)} links outside the site: {link}")


def test_the_extension_examples_of_the_api_guide_work() -> None:
    """The fault kind and the localisation mode of *Extending cosim*, run as written: a
    scenario can then name them, and the fault moves the poles of its zone by 0.5 m."""


    page = (ROOT / "docs" / "guide" / "api.md").read_text()
    section = page[page.index("## Extending cosim"):]
    blocks = re.findall(r"```python\n(.*?)```", section, flags=re.DOTALL)
    assert len(blocks) == 2
    with FAULTS.scope(), mode_scope():
        namespace: dict[str, object] = {}
        for block in blocks:
            exec(compile(block, "api.md", "exec"), namespace)
        kind = FAULTS.union()
        fault = TypeAdapter(kind).validate_python(
            {"type": "poles_knocked", "zone": {"x_m": 0.0, "y_m": 0.0, "radius_m": 5.0}})
        poles = LayoutPoles(np.array([1.0, 10.0]), np.array([0.0, 0.0]), np.full(2, 0.05),
                            np.ones(2, dtype=bool))
        fault.on_layout(poles, np.random.default_rng(0))
        assert poles.x_m.tolist() == [1.5, 10.0]
        assert cybercar(localisation={"mode": "my_filter"}).localisation.mode == "my_filter"
        assert localisation_mode("my_filter").pose_sensor is False
    assert "poles_knocked" not in {k.kind for k in FAULTS.kinds()}
