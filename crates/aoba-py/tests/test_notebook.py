"""examples/python/quickstart.ipynb runs from top to bottom without an error
(executed by nbclient on a fresh python3 kernel), and it is committed
without outputs."""

import pathlib

import pytest

NOTEBOOK = pathlib.Path(__file__).resolve().parents[3] / "examples" / "python" / "quickstart.ipynb"


def test_quickstart_is_committed_without_outputs():
    nbformat = pytest.importorskip("nbformat")
    nb = nbformat.read(NOTEBOOK, as_version=4)
    nbformat.validate(nb)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code, "the notebook has no code cell"
    for c in code:
        assert c.outputs == [] and c.execution_count is None, c.source[:60]


def test_quickstart_executes_without_errors(tmp_path):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    nb = nbformat.read(NOTEBOOK, as_version=4)
    client = nbclient.NotebookClient(
        nb, timeout=120, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}
    )
    client.execute()  # raises CellExecutionError, naming the cell, on any error
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.get("output_type") == "error"]
    # The figure and the KPIs table came out.
    assert any("image/png" in o.get("data", {}) for o in outputs)
    text = "".join(o.get("text", "") + str(o.get("data", {}).get("text/plain", "")) for o in outputs)
    assert "strongest + drift (yours)" in text and "window oracle" in text.lower().replace("_", " ")
