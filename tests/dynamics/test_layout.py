"""The written-out layout constants agree with the name tuples they index."""

import ast
import inspect

import pytest

from gncsim.dynamics import layout as L

#: Aliases of a column under a second name (the first column of a repeated block).
ALIASES = {"P_CHUTE0": "P_CHUTE0_CDA", "E_CHUTE_TRIGGER0": "E_CHUTE0_TRIGGER_TIME",
           "E_CHUTE_OPEN0": "E_CHUTE0_OPEN_TIME", "P_INFLATION0": "P_CHUTE0_FILL_TIME",
           "E_CHUTE_PEAK_FORCE0": "E_CHUTE0_PEAK_FORCE", "E_CHUTE_PEAK_DECEL0": "E_CHUTE0_PEAK_DECELERATION"}
BLOCKS = [("P_", L.PARAM_NAMES, L.N_PARAMS), ("E_", L.EVENT_NAMES, L.N_EVENTS), ("L_", L.LOG_COLUMNS, L.N_LOG)]


def _literal_assignments() -> dict[str, object]:
    """Module-level ``NAME = <int literal>`` statements of layout.py, as a type checker reads them."""
    tree = ast.parse(inspect.getsource(L))
    out = {}
    for node in tree.body:
        if isinstance(node, ast.Assign) and len(node.targets) == 1 and isinstance(node.targets[0], ast.Name):
            if isinstance(node.value, ast.Constant) and isinstance(node.value.value, int):
                out[node.targets[0].id] = node.value.value
            elif isinstance(node.value, ast.Name):
                out[node.targets[0].id] = node.value.id
    return out


@pytest.mark.parametrize("prefix, names, n", BLOCKS, ids=["params", "events", "log"])
def test_every_column_has_its_constant_written_out(prefix, names, n):
    written = _literal_assignments()
    assert len(names) == n == len(set(names))
    for i, name in enumerate(names):
        const = prefix + name.upper()
        assert written.get(const) == i, f"{const} is not written as the literal {i}"
        assert getattr(L, const) == i
    # no stale constant: every written P_/E_/L_ literal names a column (or aliases one)
    for const, value in written.items():
        if not const.startswith(prefix) or const.isupper() is False:
            continue
        if const in ALIASES:
            assert value == ALIASES[const] and getattr(L, const) == getattr(L, ALIASES[const])
        else:
            assert const[len(prefix):].lower() in {x.lower() for x in names}, f"{const} names no column"


def test_parachute_blocks_follow_the_stride():
    for k in range(L.MAX_CHUTES):
        for j, field in enumerate(("cda", "trigger", "value", "delay")):
            assert L.P_CHUTE0 + L.CHUTE_STRIDE * k + j == L.param_index(f"chute{k}_{field}")
        assert L.E_CHUTE_TRIGGER0 + k == L.EVENT_NAMES.index(f"chute{k}_trigger_time")
        assert L.E_CHUTE_OPEN0 + k == L.EVENT_NAMES.index(f"chute{k}_open_time")
