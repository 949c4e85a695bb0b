"""The truth/belief wall and the other import rules of the packages, checked on the code.

Two checks, because each sees what the other cannot:

- *closure*: each module is imported on its own, in a child forked from an interpreter that
  has loaded nothing but a few allowed third-party packages (`PRELOAD`, checked to load
  nothing watched), and what that loads, however indirectly (through poles_gis, through a
  third-party package), is compared with what the module's rule forbids; a breach is
  reported with the chain of imports that led to it;
- *source*: every import statement in a module's file, including the ones inside functions
  (which an import does not run), is compared with the same rule.

The rules (../shared/DESIGN.md, section 1): the onboard software never reaches the world, the
agent, the simulation, the scenario, the metrics, SUMO (libsumo, traci, sumolib) or pyproj;
only the bridge imports libsumo and traci, and no other world module loads them; poles_gis
never imports cosim; the metrics never import the world or the onboard software.
"""

from __future__ import annotations

import ast
import json
import os
import subprocess
import sys
from collections.abc import Iterable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SUMO = ("libsumo", "traci")
BRIDGE = "cosim.world.sumo_bridge"


@dataclass(frozen=True)
class Rule:
    """Modules (those of `package`, itself included) and what they must never load."""

    package: str
    forbidden: tuple[str, ...]
    """Module names, each with its submodules."""
    exempt: tuple[str, ...] = ()
    """Modules of the package that the rule does not cover."""

    def modules(self, root: Path = ROOT) -> list[str]:
        """The rule's modules, found from the files (nothing is imported)."""
        return [m for m in modules_of(self.package, root) if m not in self.exempt]


RULES = (
    Rule("cosim.onboard", ("cosim.world", "cosim.agent", "cosim.simulation", "cosim.scenario",
                           "cosim.metrics", *SUMO, "sumolib", "pyproj")),
    Rule("cosim.world", SUMO, exempt=(BRIDGE,)),
    Rule("cosim.metrics", ("cosim.world", "cosim.onboard")),
    Rule("poles_gis", ("cosim",)),
)

PRELOAD = ("numpy", "numba", "filterpy.kalman", "shapely")
"""Third-party packages that the rules allow and that take most of the time of an import
(filterpy loads scipy.stats): a checker loads them once, checks that they load nothing that
any rule watches, and forks a child for each module, so that what a child's import loads
among the watched modules is what a fresh interpreter's would load."""

CHECKER = r"""
import importlib, json, os, sys, traceback

def watched(name, prefixes):
    return any(name == w or name.startswith(w + ".") for w in prefixes)

class Chains:
    # A finder that finds nothing: it notes, for each watched module that gets loaded, the
    # modules whose import statements led to it (outermost first).
    def __init__(self, prefixes):
        self.prefixes, self.of = prefixes, {}
    def find_spec(self, name, path=None, target=None):
        if watched(name, self.prefixes) and name not in self.of:
            chain, frame = [name], sys._getframe(1)
            while frame is not None:
                owner = frame.f_globals.get("__name__")
                if frame.f_code.co_name == "<module>" and owner != "__main__":
                    chain.append(owner)
                frame = frame.f_back
            self.of[name] = chain[::-1]
        return None

def child(module, prefixes):
    chains = Chains(prefixes)
    sys.meta_path.insert(0, chains)
    importlib.import_module(module)
    return {n: chains.of.get(n, [n]) for n in sorted(sys.modules) if watched(n, prefixes)}

preload, jobs = json.loads(sys.argv[1]), json.loads(sys.argv[2])
for name in preload:
    importlib.import_module(name)
every = [w for _, prefixes in jobs for w in prefixes]
early = sorted(n for n in sys.modules if watched(n, every))
if early:
    sys.exit(f"the preloaded packages load watched modules: {early}")
for module, prefixes in jobs:
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.close(read)
        try:
            answer = {"loaded": child(module, prefixes)}
        except BaseException:
            answer = {"error": traceback.format_exc()}
        with os.fdopen(write, "w") as out:
            json.dump(answer, out)
        os._exit(0)
    os.close(write)
    with os.fdopen(read) as answer:
        print(json.dumps([module, json.load(answer)]))
    os.waitpid(pid, 0)
"""


def modules_of(package: str, root: Path = ROOT) -> list[str]:
    """Dotted names of a package and of every module under it, from its files."""
    base = root / package.replace(".", "/")
    names = []
    for path in sorted(base.rglob("*.py")):
        parts = path.relative_to(root).with_suffix("").parts
        names.append(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return names


def matches(name: str, prefixes: Iterable[str]) -> bool:
    """Whether `name` is one of `prefixes` or a submodule of one."""
    return any(name == p or name.startswith(p + ".") for p in prefixes)


Job = tuple[str, tuple[str, ...]]
"""A module to import, and the modules to watch for."""


def loaded_by(jobs: Sequence[Job], path: Iterable[Path] = (ROOT,),
              preload: Sequence[str] = PRELOAD) -> list[dict[str, list[str]]]:
    """For each job, the watched modules that importing its module loads, each with the
    chain of imports that loaded it (the module first). The jobs are shared among as many
    checkers as there are cores; `path` goes before the interpreters' own."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [*map(str, path), *filter(None, [os.environ.get("PYTHONPATH")])]))

    def check(share: Sequence[Job]) -> list[dict[str, list[str]]]:
        done = subprocess.run([sys.executable, "-c", CHECKER, json.dumps(list(preload)),
                               json.dumps(share)], cwd=ROOT, env=env, capture_output=True,
                              text=True, timeout=300, check=False)
        assert done.returncode == 0, done.stderr
        answers = [json.loads(line) for line in done.stdout.splitlines()]
        assert [module for module, _ in answers] == [module for module, _ in share]
        for module, answer in answers:
            assert "error" not in answer, f"importing {module} failed:\n{answer['error']}"
        return [answer["loaded"] for _, answer in answers]

    cores = min(os.cpu_count() or 1, len(jobs))
    shares = [jobs[k::cores] for k in range(cores)]
    with ThreadPoolExecutor(max_workers=cores) as pool:
        found = list(pool.map(check, shares))
    out: list[dict[str, list[str]]] = [{} for _ in jobs]
    for k, share_found in enumerate(found):
        out[k::cores] = share_found
    return out


def closure_breaches(module: str, forbidden: tuple[str, ...],
                     found: dict[str, list[str]]) -> list[str]:
    """What importing `module` loaded (`found`, from `loaded_by`) that `forbidden` forbids:
    one line per module named in `forbidden`, with the chain that first loaded it."""
    firsts: dict[str, list[str]] = {}
    for name, chain in found.items():
        top = next(p for p in forbidden if matches(name, [p]))
        firsts.setdefault(top, chain)
    return [f"{module} loads {top}: {' -> '.join(chain)}" for top, chain in firsts.items()]


def breaches(modules: Sequence[str], forbidden: tuple[str, ...],
             path: Iterable[Path] = (ROOT,), preload: Sequence[str] = PRELOAD
             ) -> dict[str, list[str]]:
    """The closure breaches of each of `modules`, each imported on its own."""
    found = loaded_by([(m, forbidden) for m in modules], path, preload)
    return {m: closure_breaches(m, forbidden, f) for m, f in zip(modules, found, strict=True)}


def imported_names(path: Path, module: str) -> list[tuple[int, str]]:
    """(line, module name) of every import in a file, wherever it stands; ``from a import
    b`` gives both ``a`` and ``a.b`` (b may be a submodule); relative imports resolved."""
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    out: list[tuple[int, str]] = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[:len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, *filter(None, [base])])
            out.append((node.lineno, base))
            out += [(node.lineno, f"{base}.{a.name}") for a in node.names]
    return out


def source_breaches(module: str, forbidden: tuple[str, ...], root: Path = ROOT) -> list[str]:
    """Import statements in `module`'s file that name a module that `forbidden` forbids."""
    stem = root / module.replace(".", "/")
    path = stem / "__init__.py" if stem.is_dir() else stem.with_suffix(".py")
    rel = path.relative_to(root)
    return sorted({f"{rel}:{line} imports {name}" for line, name in imported_names(path, module)
                   if matches(name, forbidden)})


CASES = [(rule, module) for rule in RULES for module in rule.modules()]


@pytest.fixture(scope="module")
def closures() -> dict[str, list[str]]:
    """The closure breaches of every module of every rule."""
    found = loaded_by([(module, rule.forbidden) for rule, module in CASES])
    return {f"{rule.package}:{module}": closure_breaches(module, rule.forbidden, f)
            for (rule, module), f in zip(CASES, found, strict=True)}


@pytest.mark.parametrize(("rule", "module"), CASES,
                         ids=[f"{r.package}:{m}" for r, m in CASES])
def test_importing_a_module_loads_nothing_its_rule_forbids(
        closures: dict[str, list[str]], rule: Rule, module: str) -> None:
    assert closures[f"{rule.package}:{module}"] == []


@pytest.mark.parametrize(("rule", "module"), CASES,
                         ids=[f"{r.package}:{m}" for r, m in CASES])
def test_no_import_statement_names_what_its_rule_forbids(rule: Rule, module: str) -> None:
    assert source_breaches(module, rule.forbidden) == []


@pytest.mark.parametrize("module", [m for p in ("cosim", "poles_gis") for m in modules_of(p)
                                    if m != BRIDGE])
def test_only_the_bridge_imports_libsumo_and_traci(module: str) -> None:
    assert source_breaches(module, SUMO) == []


def test_the_rules_cover_every_package_they_name() -> None:
    """A rule that matched no file would pass whatever the code does."""
    for rule in RULES:
        modules = rule.modules()
        assert rule.package in modules and len(modules) > 1, rule.package
    assert {"cosim.onboard.cybercar", "cosim.onboard.localisation", "cosim.metrics.safety",
            "poles_gis.database", "cosim.world.live_view"} <= {m for _, m in CASES}
    assert BRIDGE not in {m for _, m in CASES}
    assert BRIDGE in modules_of("cosim")


# ---------------------------------------------------------------- the checks can fail


@pytest.fixture
def breaking_package(tmp_path: Path) -> Path:
    """A package ``leaky`` whose module ``onboard_like`` imports sumolib through a helper,
    and whose module ``lazy`` imports libsumo inside a function only."""
    package = tmp_path / "leaky"
    package.mkdir()
    (package / "__init__.py").write_text('"""A package that breaks the wall."""\n')
    (package / "helper.py").write_text("import json\n\nimport sumolib\n")
    (package / "onboard_like.py").write_text("from . import helper\n")
    (package / "clean.py").write_text("import json\n")
    (package / "lazy.py").write_text("def start():\n    import libsumo\n\n"
                                     "    return libsumo\n")
    return tmp_path


def test_the_closure_check_reports_a_module_that_loads_sumolib_indirectly(
        breaking_package: Path) -> None:
    found = breaches(["leaky.onboard_like", "leaky.clean", "leaky.lazy"],
                     RULES[0].forbidden, [breaking_package, ROOT])
    assert found == {
        "leaky.onboard_like": [  # sumolib.net imports pyproj
            "leaky.onboard_like loads pyproj: "
            "leaky.onboard_like -> leaky.helper -> sumolib -> sumolib.net -> pyproj",
            "leaky.onboard_like loads sumolib: "
            "leaky.onboard_like -> leaky.helper -> sumolib"],
        "leaky.clean": [],
        "leaky.lazy": [],  # an import inside a function: for the source check
    }


def test_the_source_check_reports_an_import_inside_a_function(breaking_package: Path) -> None:
    forbidden = RULES[0].forbidden
    assert source_breaches("leaky.lazy", forbidden, breaking_package) == [
        "leaky/lazy.py:2 imports libsumo"]
    assert source_breaches("leaky.helper", forbidden, breaking_package) == [
        "leaky/helper.py:3 imports sumolib"]
    assert source_breaches("leaky.onboard_like", ("leaky.helper",),
                           breaking_package) == ["leaky/onboard_like.py:1 imports "
                                                 "leaky.helper"]
    assert source_breaches("leaky.clean", forbidden, breaking_package) == []


def test_the_closure_check_sees_the_chain_through_poles_gis() -> None:
    """The breach of the wall before Pole left poles_gis.layout: the pole database imported
    it, and so did every onboard module through the database. Checked as an onboard module,
    poles_gis.layout is refused, naming its chain to sumolib and pyproj."""
    found = breaches(["poles_gis.layout"], RULES[0].forbidden, preload=())["poles_gis.layout"]
    assert "poles_gis.layout loads sumolib: poles_gis.layout -> poles_gis.network -> sumolib" \
        in found
    assert any(line.startswith("poles_gis.layout loads pyproj: poles_gis.layout -> "
                               "poles_gis.network -> ") for line in found)


def test_a_preloaded_package_may_not_load_what_a_rule_watches() -> None:
    with pytest.raises(AssertionError, match=r"preloaded packages load watched modules: "
                                             r"\['numpy'"):
        loaded_by([("json", ("numpy",))], preload=("numpy",))
