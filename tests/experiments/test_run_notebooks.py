"""experiments.run_notebooks: what it strips from a run, and its command line."""

from __future__ import annotations

import pytest

from experiments.run_notebooks import clean, errors, main, text_outputs


def _notebook() -> object:
    from nbformat.v4 import new_code_cell, new_notebook, new_output

    cell = new_code_cell("print('a'); print('b')", execution_count=1)
    cell.metadata["execution"] = {"iopub.execute_input": "2026-12-21T17:04:14.160773Z"}
    cell.outputs = [
        new_output("stream", name="stdout", text="a\n"),
        new_output("stream", name="stdout", text="b\n"),
        new_output("display_data", data={"image/png": "iVBOR", "text/plain": "<Figure>"}),
    ]
    failing = new_code_cell("1 / 0", execution_count=2)
    failing.outputs = [new_output("error", ename="ZeroDivisionError", evalue="division by zero")]
    nb = new_notebook(cells=[cell, failing])
    nb.metadata["language_info"] = {"name": "python", "version": "3.11.7"}
    return nb


def test_clean_drops_timestamps_and_version_and_merges_stream_chunks() -> None:
    nb = clean(_notebook())
    assert "execution" not in nb.cells[0].metadata
    assert nb.metadata["language_info"] == {"name": "python"}
    assert nb.cells[0].execution_count == 1
    assert text_outputs(nb) == [["[stdout] a\nb\n", "<image/png>"], ["[error]"]]


def test_errors_name_the_cell() -> None:
    assert errors(_notebook()) == ["cell 1: ZeroDivisionError: division by zero"]


def test_an_unknown_notebook_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["no_such_notebook"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no notebook 'no_such_notebook'" in err
    assert "02_paper_example_plan" in err
