"""The examples of SSRS in a plain TorchRL loop (examples/), run at a tiny budget: Z grows, rows get shaped, the
estimator's losses are finite; and each stays short enough to read in one sitting."""
import ast
import importlib.util
import math
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def load(name: str):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def user_code_lines(path: Path) -> int:
    """Lines of code, not counting blank lines, comments and docstrings."""
    tree = ast.parse(path.read_text())
    docstrings = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.FunctionDef, ast.ClassDef)) and ast.get_docstring(node) is not None:
            doc = node.body[0]
            docstrings |= set(range(doc.lineno, doc.end_lineno + 1))
    lines = path.read_text().splitlines()
    return sum(1 for i, line in enumerate(lines, 1) if line.strip() and not line.strip().startswith("#") and i not in docstrings)


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.py")), ids=lambda p: p.name)
def test_an_example_is_under_100_lines_of_user_code(path):
    assert user_code_lines(path) < 100


def test_the_ddpg_fetch_reach_example_grows_z_shapes_rows_and_trains_the_estimator():
    example = load("ddpg_fetch_reach_ssrs")
    # a tiny budget: 500 env steps of learning, an estimator step per backbone update, λ = 0.5 and p_u = 1 so the
    # young estimator's first confident rows are shaped
    stats = example.main(total_frames=1500, init_random_frames=1000, updates_per_batch=10, batch_size=64,
                         update_every=1, p_u=1.0, threshold=0.5)
    assert stats["env_steps"] == 1500
    assert stats["reward_set_size"] == 2 and stats["labelled"] > 0  # Z = {-1, 0}: random play reached the goal
    assert 0 < stats["shaped_rows"] < stats["sampled_rows"]
    assert stats["estimator_steps"] == len(stats["estimator_losses"]) > 0
    assert all(math.isfinite(x) for x in stats["estimator_losses"])
