"""Fuzzing the loaders a user feeds by hand: recipes, splits, outcomes and predictions. Whatever the
bytes, a loader returns a record or raises InputError (one line naming the file): never another
exception, which the CLI would print as a traceback."""

import csv
import io
import json
import shutil
import tempfile
from pathlib import Path

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from topobench_sim.errors import InputError
from topobench_sim.evaluation import load_suite
from topobench_sim.generate.recipe import load_generator
from topobench_sim.io.outcomes import read_outcomes, read_predictions
from topobench_sim.io.split import read_split
from topobench_sim.world.recipe import load_recipe

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "tests" / "data" / "example-split"
# Derandomized: CI runs the same examples every time (a deeper random search: raise max_examples
# and drop derandomize locally).
FUZZ = settings(max_examples=200, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])

scalars = (st.none() | st.booleans() | st.integers(-10**6, 10**6) | st.floats(allow_nan=True, allow_infinity=True)
           | st.text(max_size=12))
values = st.recursive(scalars, lambda c: st.lists(c, max_size=4) | st.dictionaries(st.text(max_size=8), c, max_size=4),
                      max_leaves=8)
junk = st.binary(max_size=300) | st.text(max_size=300).map(lambda t: t.encode("utf-8", "surrogatepass"))


def _paths(obj, prefix=()):
    """Every key path inside a JSON-like object (the mutation sites)."""
    yield prefix
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _paths(v, prefix + (i,))


@st.composite
def mutated(draw, base):
    """`base` with a few fields replaced by arbitrary values, deleted, or unknown ones added."""
    obj = json.loads(json.dumps(base))
    for _ in range(draw(st.integers(1, 3))):
        paths = list(_paths(obj))
        path = draw(st.sampled_from(paths))
        action = draw(st.sampled_from(["replace", "delete", "add"]))
        if not path:
            obj = draw(values) if action == "replace" else obj
            continue
        parent = obj
        for k in path[:-1]:
            parent = parent[k]
        if action == "replace":
            parent[path[-1]] = draw(values)
        elif action == "delete":
            del parent[path[-1]]
        elif isinstance(parent, dict):
            parent[draw(st.text(min_size=1, max_size=8))] = draw(values)
        if not isinstance(obj, (dict, list)):
            break
    return obj


def _file_bytes(draw, base, dump) -> bytes:
    if draw(st.integers(0, 4)) == 0:
        return draw(junk)
    return dump(draw(mutated(base))).encode("utf-8", "surrogatepass")


def _loads_or_input_error(load, *args):
    try:
        load(*args)
    except InputError as err:
        assert "\n" not in str(err).strip(), "an error is one line"


SCENE = yaml.safe_load((ROOT / "scenes" / "corridor-rooms.yaml").read_text())
GENERATOR = {**yaml.safe_load((ROOT / "generators" / "demo.yaml").read_text()), "scenes": ["scene.yaml"]}
SUITE = yaml.safe_load((ROOT / "eval" / "topobench.yaml").read_text())
_yaml_dump = lambda o: yaml.safe_dump(o, allow_unicode=True)  # noqa: E731


@FUZZ
@given(st.data())
def test_generator_recipe_loader(data):
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        (tmp / "scene.yaml").write_text(yaml.safe_dump(SCENE))
        (tmp / "g.yaml").write_bytes(_file_bytes(data.draw, GENERATOR, _yaml_dump))
        _loads_or_input_error(load_generator, tmp / "g.yaml")


@FUZZ
@given(st.data())
def test_scene_recipe_loader(data):
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "s.yaml").write_bytes(_file_bytes(data.draw, SCENE, _yaml_dump))
        _loads_or_input_error(load_recipe, Path(tmp) / "s.yaml")


@FUZZ
@given(st.data())
def test_suite_loader(data):
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "e.yaml").write_bytes(_file_bytes(data.draw, SUITE, _yaml_dump))
        _loads_or_input_error(load_suite, Path(tmp) / "e.yaml")


SPLIT_JSON = json.loads((EXAMPLE / "split.json").read_text())
CASES = [json.loads(line) for line in (EXAMPLE / "cases.jsonl").read_text().splitlines() if line.strip()]


def _split_folder(tmp: Path) -> Path:
    split = tmp / "split"
    split.mkdir()
    shutil.copytree(EXAMPLE / "traversals", split / "traversals", ignore=shutil.ignore_patterns("*.png"))
    return split


@FUZZ
@given(st.data())
def test_split_loader(data):
    with tempfile.TemporaryDirectory() as tmp:
        split = _split_folder(Path(tmp))
        cases = list(CASES[:4])
        if data.draw(st.booleans()):
            (split / "split.json").write_bytes(_file_bytes(data.draw, SPLIT_JSON, json.dumps))
            text = "\n".join(json.dumps(c) for c in cases).encode()
        else:
            (split / "split.json").write_text(json.dumps(SPLIT_JSON))
            i = data.draw(st.integers(0, len(cases) - 1))
            lines = [json.dumps(c).encode() for c in cases]
            lines[i] = _file_bytes(data.draw, cases[i], json.dumps)
            text = b"\n".join(lines)
        (split / "cases.jsonl").write_bytes(text)
        _loads_or_input_error(read_split, split)


CELLS = st.sampled_from(["0", "1", "-1", "2", "0.5", "nan", "inf", "", "A+P", "P.O.", "A.O.", "test", "val",
                         CASES[0]["id"], CASES[1]["id"], " 1 ", "1e400"]) | st.text(max_size=6)
COLUMNS = st.sampled_from(["case_id", "type", "success", "role", "tau", "prediction", "x", ""])


@st.composite
def csv_bytes(draw, required):
    if draw(st.integers(0, 4)) == 0:
        return draw(junk)
    header = draw(st.permutations(required)) if draw(st.booleans()) else draw(st.lists(COLUMNS, max_size=6))
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(header)
    for _ in range(draw(st.integers(0, 6))):
        w.writerow(draw(st.lists(CELLS, min_size=max(0, len(header) - 1), max_size=len(header) + 1)))
    return buf.getvalue().encode("utf-8", "surrogatepass")


@FUZZ
@given(csv_bytes(("case_id", "type", "success", "role", "tau")))
def test_outcomes_loader(content):
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "o.csv").write_bytes(content)
        _loads_or_input_error(read_outcomes, Path(tmp) / "o.csv")


SPLIT = read_split(EXAMPLE)


@FUZZ
@given(csv_bytes(("case_id", "tau", "prediction")))
def test_predictions_loader(content):
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "p.csv").write_bytes(content)
        _loads_or_input_error(read_predictions, Path(tmp) / "p.csv", SPLIT, EXAMPLE)


def test_the_fuzzers_reach_valid_files():
    """The mutation bases themselves load, so the fuzzers start from files that pass."""
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        (tmp / "scene.yaml").write_text(yaml.safe_dump(SCENE))
        (tmp / "g.yaml").write_text(yaml.safe_dump(GENERATOR))
        assert load_generator(tmp / "g.yaml").name == "demo"
        split = _split_folder(tmp)
        (split / "split.json").write_text(json.dumps(SPLIT_JSON))
        (split / "cases.jsonl").write_text("\n".join(json.dumps(c) for c in CASES[:4]))
        assert len(read_split(split).cases) == 4
    assert read_outcomes(EXAMPLE / "outcomes.csv").success.size > 0
