"""pcc-rt --plan-stream on the command line: the options (the plan source, --plan-timeout, the
ring's --stream-lead and --ring-kib, --plan-samples only for a file), and the bounded wait when
nothing is streamed (memq://, in process: no network). Streams between processes are tested in a network
namespace (firmware/rt/test/plan_stream_netns_test.sh)."""
import os
import subprocess
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BUILD = Path(os.environ.get("PCC_BUILD_DIR", ROOT / "build"))
RT = BUILD / "bin" / "pcc-rt"
ARM = ROOT / "arms" / "anthropomorphic_3r.yaml"


def rt(*args):
    return subprocess.run([RT, "--arm", ARM, *args], capture_output=True, text=True, timeout=60)


def one_line(res, text):
    assert res.returncode == 2, res
    assert res.stdout == "", res.stdout
    assert res.stderr.splitlines() == [text], res.stderr


def test_exactly_one_plan_source(tmp_path):
    both = "pcc-rt: give exactly one of --plan FILE and --plan-stream (see --help)"
    one_line(rt(), both)
    one_line(rt("--plan", tmp_path / "p.lcm", "--plan-stream"), both)
    one_line(rt("--plan", tmp_path / "p.lcm", "--plan-timeout", "3"),
             "pcc-rt: --plan-timeout: only with --plan-stream")
    one_line(rt("--plan-stream", "--plan-timeout", "soon"),
             "pcc-rt: --plan-timeout: a number of seconds in [0.001, 86400], got soon")
    one_line(rt("--plan-stream", "--plan-timeout", "0"),
             "pcc-rt: --plan-timeout: a number of seconds in [0.001, 86400], got 0")
    one_line(rt("--plan-stream", "--plan-timeout"), "pcc-rt: missing value after --plan-timeout")
    res = subprocess.run([RT, "--help"], capture_output=True, text=True)
    assert res.returncode == 0
    for option in ("--plan-stream", "--plan-timeout", "--stream-lead", "--ring-kib"):
        assert option in res.stdout, option


def test_ring_options(tmp_path):
    only = "pcc-rt: --stream-lead, --ring-kib: only with --plan-stream"
    one_line(rt("--plan", tmp_path / "p.lcm", "--stream-lead", "2"), only)
    one_line(rt("--plan", tmp_path / "p.lcm", "--ring-kib", "8"), only)
    for bad in ("-1", "3601", "soon"):
        one_line(rt("--plan-stream", "--stream-lead", bad), f"pcc-rt: --stream-lead: seconds in [0, 3600], got {bad}")
    for bad in ("0", "16385", "1.5"):
        one_line(rt("--plan-stream", "--ring-kib", bad), f"pcc-rt: --ring-kib: KiB in [1, 16384], got {bad}")
    one_line(rt("--plan-stream", "--ring-kib"), "pcc-rt: missing value after --ring-kib")


def test_plan_samples_only_of_a_file_played_a_number_of_turns(tmp_path):
    refusal = "pcc-rt: --plan-samples: a plan file played a number of turns, not a stream or forever"
    one_line(rt("--plan-stream", "--plan-samples", tmp_path / "s.csv"), refusal)
    one_line(rt("--plan", tmp_path / "p.lcm", "--turns", "forever", "--plan-samples", tmp_path / "s.csv"), refusal)
    assert not (tmp_path / "s.csv").exists()


def test_nothing_streamed_times_out():
    start = time.monotonic()
    res = rt("--plan-stream", "--lcm-url", "memq://", "--plan-timeout", "0.3", "--loopback")
    waited = time.monotonic() - start
    one_line(res, "pcc-rt: plan stream: no plan header within 0.3 s (0 knots without one ignored)")
    assert 0.3 <= waited < 5.0, waited


def test_stream_that_cannot_open_is_a_transport_error():
    res = rt("--plan-stream", "--lcm-url", "nosuch://", "--plan-timeout", "0.3")
    assert res.returncode == 1, res
    assert res.stderr.splitlines()[-1] == "pcc-rt: plan stream: cannot open LCM 'nosuch://'", res.stderr
