"""The paper's section 4 claims, with numbers."""

import pytest

from mr_suspension_env import paper


@pytest.fixture(scope="module")
def table():
    rows = paper.table_rows(paper.run_scenarios(dt=0.002))
    return {(r["road"], r["damper"]): r for r in rows}


@pytest.mark.parametrize("road", ["harmonic", "step"])
def test_mr_at_0V_is_close_to_passive(table, road):
    # "the behavior of the MR-damper at zero volt and the conventional passive damper nearly the same"
    for q in ("a_body_rms", "sws_rms", "dtl_rms"):
        ratio = table[(road, "MR 0 V")][q] / table[(road, "passive")][q]
        assert 0.8 < ratio < 1.2, (q, ratio)


def test_mr_at_2V_cuts_harmonic_sws_and_body_acceleration(table):
    passive, mr2 = table[("harmonic", "passive")], table[("harmonic", "MR 2 V")]
    assert mr2["sws_peak"] < 0.5 * passive["sws_peak"]
    assert mr2["a_body_rms"] < 0.7 * passive["a_body_rms"]
    assert mr2["dtl_rms"] < passive["dtl_rms"]


def test_step_sws_settles_faster_at_2V(table):
    assert table[("step", "MR 2 V")]["sws_settling_time_s"] < 0.6 * table[("step", "passive")]["sws_settling_time_s"]


def test_reproduce_writes_figures_and_table(tmp_path):
    files = paper.reproduce(tmp_path, dt=0.005)
    for key in ("fig18", "fig19", "fig20", "step_loops"):
        assert files[key].stat().st_size > 10_000
        assert files[key].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = files["table_md"].read_text()
    assert text.count("\n") == 8 and "MR 2 V" in text


def test_section4_runs_with_the_measured_damper_at_its_current_range():
    from mr_suspension_env.identify import mr_damper_params
    from mr_suspension_env.params import MRDamperParams

    mr = MRDamperParams(**mr_damper_params("measured"))
    scenarios = paper.run_scenarios(dt=0.01, mr=mr, unit="A")
    assert [s.label for s in scenarios[:3]] == ["passive", "MR 0 A", "MR 1 A"]
    rows = {(r["road"], r["damper"]): r for r in paper.table_rows(scenarios)}
    # more current, less travel: the fitted damper's c0, c1 and α grow with the current
    assert rows[("harmonic", "MR 1 A")]["sws_rms"] < 0.5 * rows[("harmonic", "MR 0 A")]["sws_rms"]
