"""The timing section."""

from aerotail.report.markdown import render_markdown
from aerotail.report.sections.timing import timing_section


def test_each_stage_and_the_total_of_those_timed():
    markdown = render_markdown(timing_section({"timing": {"frames": 0.4, "cfd": 4000.0, "prints": "n/a"}}))
    assert "| frames | 0.4 s |\n| cfd | 1 h 07 min |\n| prints | n/a |\n| total | 1 h 07 min |" in markdown
    assert render_markdown(timing_section({"timing": {}})) == "No timings recorded.\n"


def test_stages_alongside_are_marked_and_the_study_gives_its_own_wall_time_and_cores_busy():
    use = {"frames": {"started_s": 0.0, "wall_s": 2.0, "cpu_s": 2.0, "cores": 2, "utilisation": 0.5,
                      "alongside": False},
           "cfd": {"started_s": 2.0, "wall_s": 100.0, "cpu_s": 190.0, "cores": 2, "utilisation": 0.95,
                   "alongside": False},
           "prints": {"started_s": 2.5, "wall_s": 30.0, "cpu_s": 58.0, "cores": 2, "utilisation": 0.9667,
                      "alongside": True}}
    summary = {"timing": {"frames": 2.0, "cfd": 100.0, "prints": 30.0},
               "cores": {"wall_s": 102.0, "cpu_s": 192.0, "cores": 2, "utilisation": 0.9412, "stages": use}}
    markdown = render_markdown(timing_section(summary))
    assert "| cfd | 2.0 s | 1 min 40 s | 95 % |" in markdown
    assert "| prints (alongside) | 2.5 s | 30.0 s | 97 % |" in markdown
    # The study's own wall time, not the stages' sum (132 s).
    assert "| study | 0.0 s | 1 min 42 s | 94 % |" in markdown
    assert "over wall time x 2 cores" in markdown
