"""docs/tutorial.md as a user runs it: its files written and its shell blocks run in order, exactly
as the document has them, in a fresh folder that holds only links to the build and tools/. Then
what the document says they print and produce: check-arm's report as shown, both plans
completed with the costs it names, the refusal of the plan for the longer arm, the run of
pcc-rt against pcc-sim over LCM in a network namespace and the report on its log."""
import functools
import json
import os
import re
import signal
import subprocess

import pytest

from conftest import BUILD, ROOT

DOC = ROOT / "docs" / "tutorial.md"
FENCE = re.compile(r"^```(\w+)(?: file=(\S+))?\n(.*?)^```$", re.S | re.M)
MARK = "@@ block "


@functools.cache
def blocks():
    """(language, file or None, text) of every fenced block, in order."""
    return [(m[1], m[2], m[3]) for m in FENCE.finditer(DOC.read_text())]


def test_the_document_has_what_the_test_runs():
    b = blocks()
    files = [f for _, f, _ in b if f]
    assert files == ["my_arm/my_4r.yaml", "my_arm/wipe.yaml", "my_arm/play.sh"]
    commands = [t for lang, f, t in b if lang == "sh" and not f]
    assert len(commands) == 8 and commands[0].startswith("export PATH=$PWD/build/bin:$PATH")
    # the check-arm report follows its command
    i = next(k for k, (_, _, t) in enumerate(b) if t.startswith("pcc-plan check-arm"))
    assert b[i + 1][0] == "text"


@pytest.fixture(scope="module")
def tutorial(tmp_path_factory):
    """Runs the tutorial in a fresh folder; returns (folder, {block index: its stdout})."""
    work = tmp_path_factory.mktemp("tutorial")
    os.symlink(BUILD, work / "build")
    os.symlink(ROOT / "tools", work / "tools")
    script = ["set -e"]
    for k, (lang, file, text) in enumerate(blocks()):
        if file:
            (work / file).parent.mkdir(parents=True, exist_ok=True)
            (work / file).write_text(text)
        elif lang == "sh":
            script += [f"echo '{MARK}{k}'", text]
    # its own session: whatever it leaves running is killed by the group's id (its PID)
    p = subprocess.Popen(["bash", "-c", "\n".join(script)], cwd=work, stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True, start_new_session=True)
    try:
        out, _ = p.communicate(timeout=400)
    finally:
        try:
            os.killpg(p.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    if p.returncode == 77 and "SKIP:" in out:
        pytest.skip(out.strip().splitlines()[-1])
    assert p.returncode == 0, out[-3000:]
    parts = {}
    for chunk in out.split(MARK)[1:]:
        k, _, text = chunk.partition("\n")
        parts[int(k)] = text
    return work, parts


def output_of(parts, prefix):
    b = blocks()
    k = next(k for k, (lang, f, t) in enumerate(b) if lang == "sh" and not f and t.startswith(prefix))
    return k, parts[k]


def test_check_arm_prints_what_the_tutorial_shows(tutorial):
    _, parts = tutorial
    k, out = output_of(parts, "pcc-plan check-arm")
    assert out == blocks()[k + 1][2]


def test_both_plans_complete_with_the_costs_the_tutorial_names(tutorial):
    work, _ = tutorial
    inst = json.loads((work / "my_arm" / "instantaneous.json").read_text())
    opt = json.loads((work / "my_arm" / "optimize.json").read_text())
    assert inst["status"] == opt["status"] == "completed"
    assert inst["max_task_error"] < 1e-9 and opt["max_task_error"] < 1e-9
    assert inst["cost"] == pytest.approx(4.064, abs=5e-4)  # "4.064 for instantaneous"
    assert opt["cost"] == pytest.approx(0.946, abs=5e-4)   # "0.946 for optimize"
    costs = sorted(o["cost"] for o in opt["local_optima"])
    assert len(costs) == 7 and costs[0] == opt["cost"] and costs[-1] == pytest.approx(1.33, abs=5e-3)
    assert opt["plan"]["file"].endswith("plan.lcm") and (work / "my_arm" / "plan.lcm").stat().st_size == \
        opt["plan"]["bytes"]
    for png in ("instantaneous.png", "optimize.png", "ee_path.png", "actuator_cmd.png", "timing.png"):
        assert (work / "my_arm" / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", png


def test_the_plan_is_checked_and_refused_for_the_longer_arm(tutorial):
    _, parts = tutorial
    _, ok = output_of(parts, "pcc-rt --check")
    assert re.fullmatch(r"pcc-rt: plan my_arm/plan.lcm ok: \d+ knots, 1 passes of 4 s, ramps 1 s, 5001 ticks at "
                        r"1000 us, arm 'my-4r'\n", ok), ok
    _, refused = output_of(parts, "sed 's/length: 0.3,/length: 0.31,/'")
    line, status = refused.splitlines()
    assert line.startswith("pcc-rt: my_arm/plan.lcm: plan: made for arm 'my-4r' (crc "), line
    assert line.endswith(": link 2 length: plan 0.3, arm file 0.31"), line
    assert status == "refused: exit status 2"


def test_the_run_and_its_report(tutorial):
    work, parts = tutorial
    _, played = output_of(parts, "tools/netns_run.sh sh my_arm/play.sh")
    rt = (work / "my_arm" / "rt.txt").read_text()
    assert rt in played
    m = re.search(r"ticks (\d+) state (\w+) plan_index (\d+) .* task_error_max (\S+) ", rt)
    assert m, rt
    # every tick of the plan played; more in INIT until the simulator's first joint state
    assert (m[2], int(m[3])) == ("RUN", 5000) and int(m[1]) >= 5000
    assert float(m[4]) < 1e-9
    # the simulator applied the runtime's commands, one a tick, none refused
    sim = re.search(r" (\d+) commands, ignored 0 .* 3 probes \(0 failed", (work / "my_arm" / "sim.txt").read_text())
    assert sim and 5000 <= int(sim[1]) <= int(m[1])
    r = json.loads((work / "my_arm" / "report.json").read_text())
    assert r["plan"]["arm"] == "my-4r" and r["plan"]["n_q"] == 8
    assert r["commands_out_of_range"] == 0
    # the tutorial: 4.3e-8 L from the task and probes 1.8e-5 from the plan with the playout buffer
    # (the same in eight runs); without it 1e-4 to 4e-4 L and 2e-5 to 7e-4
    assert r["max_ee_pos_err"] < 1e-6
    assert r["compliance_probes"] == 3 and r["compliance_probe_rel_err"] < 1e-4
