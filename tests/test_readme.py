"""README's measured tables are the files in docs/ they are spliced from (scripts/results.py)."""

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _results():
    spec = importlib.util.spec_from_file_location("results", ROOT / "scripts" / "results.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_readme_tables_match_docs():
    results = _results()
    text = (ROOT / "README.md").read_text()
    blocks = results.BLOCK.findall(text)
    assert len(blocks) >= 5  # section 4, training, ranking, model comparison, fit ranking
    assert results.spliced(text) == text, "README.md differs from docs/: run `python scripts/results.py splice`"


def test_the_write_ups_readme_links_to_match_docs_too():
    results = _results()
    readme = (ROOT / "README.md").read_text()
    for doc in results.DOCUMENTS[1:]:
        text = doc.read_text()
        assert doc.relative_to(ROOT).as_posix() in readme  # linked from README
        assert results.spliced(text) == text, f"{doc} differs from docs/: run `python scripts/results.py splice`"


def test_every_spliced_table_says_when_and_how_it_was_made():
    results = _results()
    for doc in results.DOCUMENTS:
        for m in results.BLOCK.finditer(doc.read_text()):
            first = (ROOT / m["path"]).read_text().splitlines()[0]
            assert first.startswith("_Made by `") and " on 20" in first, (m["path"], first)


def test_splice_replaces_a_stale_table(tmp_path):
    results = _results()
    path = next(results.BLOCK.finditer((ROOT / "README.md").read_text()))["path"]
    stale = f"intro\n<!-- results: {path} -->\n| old | table |\n<!-- /results -->\nend\n"
    fresh = results.spliced(stale)
    assert "| old | table |" not in fresh and (ROOT / path).read_text().rstrip("\n") in fresh
    assert fresh.startswith("intro\n") and fresh.endswith("<!-- /results -->\nend\n")
