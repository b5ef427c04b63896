"""sextant.plan_run: the plan `sextant run` makes (sextant/plan/run_plan.h), from Python, with
the same checks (InputError where the run exits 2). No process is started."""
import os

import pytest

import sextant
from conftest import SCENARIOS, sextant as run_cli

FIG12 = os.path.join(SCENARIOS, "fig12_frameless_3d.yaml")


def test_the_plan_of_a_gallery_run(monkeypatch):
    monkeypatch.delenv("SEXTANT_DOMAIN", raising=False)
    plan = sextant.plan_run(FIG12)
    assert (plan.mode, plan.domain, plan.agents) == ("lockstep", 0, 8)
    assert (plan.discovery, plan.topics, plan.scheduling) == ("simple", "shared", "batch")
    assert plan.agent_program == "sextant-agent"
    assert plan.profile_file.endswith("profiles/loopback.xml")
    assert os.path.exists(plan.profile_file)


def test_overrides_and_the_environment(monkeypatch):
    monkeypatch.setenv("SEXTANT_DOMAIN", "17")
    assert sextant.plan_run(FIG12).domain == 17
    plan = sextant.plan_run(FIG12, mode="realtime", domain=23, secure=True)
    assert (plan.mode, plan.domain, plan.scheduling, plan.topics) == \
        ("realtime", 23, "normal", "per-agent")


@pytest.mark.parametrize("options,cli,message", [
    (dict(topics="shared", secure=True), ["--topics", "shared", "--secure"], "--topics shared"),
    (dict(domain=240), ["--domain", "240"], "240"),
    (dict(agent_program=FIG12), ["--agent-program", FIG12], "not an executable file"),
])
def test_what_the_run_refuses_the_plan_refuses(work, options, cli, message):
    with pytest.raises(sextant.InputError, match=message):
        sextant.plan_run(FIG12, **options)
    result = run_cli("run", FIG12, "--out", work / "run", "--no-plot", *cli, check=False)
    assert result.returncode == 2 and message in result.stderr, result.stderr
