"""pcc-plan check-arm: what it derives from the shipped arm files (reach, redundancy per task kind,
VSA constants, the CAN bus loads of docs/can.md), its JSON summary, and its refusals."""
import json
import subprocess

import pytest

from conftest import PLAN, ROOT

ARMS = ROOT / "arms"


def check_arm(*args):
    p = subprocess.run([str(PLAN), "check-arm", *map(str, args)], capture_output=True, text=True, timeout=60)
    return p.returncode, p.stdout, p.stderr


def derived(tmp_path, arm, *extra):
    out = tmp_path / "arm.json"
    rc, stdout, err = check_arm(ARMS / arm, "--summary", out, *extra)
    assert rc == 0 and err == "", err
    return json.loads(out.read_text()), stdout


def test_the_vertical_3r_fits_classic_can(tmp_path):
    d, out = derived(tmp_path, "anthropomorphic_3r.yaml")
    assert (d["arm"], d["joints"], d["gravity"]) == ("anthropomorphic-3r", 3, [0.0, -1.0])
    assert d["reach"] == pytest.approx(1.0, abs=1e-15) and d["weight"] == pytest.approx(1.0, abs=1e-15)
    # xi = ln(1e4) / (pi / 2) (pcc_vsa.h)
    assert [v["xi"] for v in d["vsa"]] == pytest.approx([5.863484791035423] * 3, abs=1e-12)
    r = d["redundancy"]
    assert [r[k]["k"] for k in ("particle", "general", "particle-kinematic", "general-kinematic")] == [1, -3, 1, 0]
    assert r["particle"]["modes"] == ["instantaneous", "optimize", "global", "roadmap", "multistart"]
    assert r["general"]["modes"] == []
    can = d["can"]
    # docs/can.md "Bus load": 3R classic 67.9 %, FD at 2 Mbit/s 36.8 %, FD + MAC 50.8 %
    assert can["classic"]["frames_per_tick"] == [2, 3] and can["classic"]["load"] == pytest.approx(0.6788, abs=1e-4)
    assert can["fd"]["load"] == pytest.approx(0.3679, abs=1e-4)
    assert can["fd_mac"]["load"] == pytest.approx(0.5079, abs=1e-4)
    assert can["needs"] == "classic" and can["classic"]["fits"]
    assert "-> classic CAN fits\n" in out
    assert "  particle             6 - 5 =  1  instantaneous, optimize, global, roadmap, multistart  (the runtime's coordinates)\n" in out


def test_the_5r_needs_can_fd_at_1_khz_and_fits_classic_at_500_hz(tmp_path):
    d, out = derived(tmp_path, "planar_5r.yaml")
    assert d["runtime"]["coordinates"] == "general" and d["redundancy"]["general"]["k"] == 1
    assert d["can"]["classic"]["load"] == pytest.approx(1.2207, abs=1e-4)  # 122.1 %
    assert d["can"]["fd"]["load"] == pytest.approx(0.5079, abs=1e-4)       # 50.8 %
    assert d["can"]["fd_mac"]["load"] == pytest.approx(0.6679, abs=1e-4)   # 66.8 %
    assert d["can"]["needs"] == "fd" and "needs CAN FD" in out
    # the load at the budget: 70 % of the bus between 500 Hz (61.3 %) and 1 kHz
    assert 500 < d["can"]["classic"]["max_rate_hz"] < 600
    d500, _ = derived(tmp_path, "planar_5r.yaml", "--rate", "500")
    assert d500["can"]["classic"]["load"] == pytest.approx(0.6132, abs=1e-4) and d500["can"]["needs"] == "classic"


def test_bad_input_is_one_line_and_writes_nothing(tmp_path):
    out = tmp_path / "arm.json"
    bad = ROOT / "tests" / "bad_input" / "arm" / "joint_limits_beyond_primary.yaml"
    rc, stdout, err = check_arm(bad, "--summary", out)
    assert rc == 2 and stdout == "" and not out.exists()
    assert err == (f"pcc-plan: {bad}: runtime.actuator.primary: [-6.28319, 6.28319] does not hold joint 1's "
                   "limits [-7, 7] (arm.joint_limits)\n")
    for args, msg in [((), "check-arm: expected an arm file (see check-arm --help)"),
                      ((ARMS / "planar_5r.yaml", "--rate", "0"), "--rate: expected a rate in (0, 1e6] Hz, got '0'"),
                      ((ARMS / "planar_5r.yaml", "--rate"), "--rate: missing value"),
                      ((ARMS / "planar_5r.yaml", "--turns", "2"), "unknown option '--turns' (see check-arm --help)"),
                      ((tmp_path / "none.yaml",), f"{tmp_path / 'none.yaml'}: cannot open")]:
        rc, stdout, err = check_arm(*args)
        assert (rc, stdout, err) == (2, "", f"pcc-plan: {msg}\n")
    rc, stdout, _ = check_arm("--help")
    assert rc == 0 and stdout.startswith("usage: pcc-plan check-arm ARM.yaml")
