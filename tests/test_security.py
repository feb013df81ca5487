"""The command lines of authentication and signing (docs/security.md): pcc-keygen's files,
pcc-plan --sign, pcc-rt --trust-key and --auth-key, pcc-sim --auth-key, and the Python tools
(tools/pcc_auth.py against the C implementation, tools/lcmlog.py --auth-key, tools/pcc_offset.py).
Every refusal is one line and exit 2 before anything runs."""
import json
import os
import stat
import subprocess
import sys
import zlib

import pytest

from conftest import BUILD, ROOT, TASKS, run_plan

sys.path.insert(0, str(ROOT / "tools"))
import lcmlog  # noqa: E402
import pcc_auth  # noqa: E402

BIN = BUILD / "bin"
ARM = ROOT / "arms" / "anthropomorphic_3r.yaml"
PCC = lcmlog.load_types(BUILD)


def run(*args, timeout=120):
    p = subprocess.run([str(a) for a in args], capture_output=True, text=True, timeout=timeout)
    return p.returncode, p.stdout, p.stderr


def one_line_exit_2(*args):
    rc, out, err = run(*args)
    assert rc == 2, (rc, out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert out == "", out
    return lines[0]


@pytest.fixture(scope="module")
def keys(tmp_path_factory):
    d = tmp_path_factory.mktemp("keys")
    for kind, name in (("hmac", "lab.key"), ("sign", "planner.key"), ("sign", "other.key")):
        rc, out, err = run(BIN / "pcc-keygen", kind, d / name)
        assert rc == 0, err
    return d


@pytest.fixture(scope="module")
def plans(tmp_path_factory, keys):
    """A 0.3 s block plan, unsigned and signed by planner.key."""
    d = tmp_path_factory.mktemp("signed")
    task = d / "block.yaml"
    task.write_text((TASKS / "block_3r.yaml").read_text().replace("duration_s: 10,", "duration_s: 0.3,"))
    for name, extra in (("plain.lcm", []), ("signed.lcm", ["--sign", keys / "planner.key"])):
        rc, _, err = run_plan("instantaneous", task, "--out", d / name, "--summary", d / (name + ".json"), *extra)
        assert rc == 0, err
    return d


def test_keygen_writes_owner_only_secrets_and_readable_public_keys(keys):
    mode = lambda p: stat.S_IMODE(os.stat(p).st_mode)  # noqa: E731
    assert mode(keys / "lab.key") == 0o600 and mode(keys / "planner.key") == 0o600
    assert mode(keys / "planner.key.pub") == 0o644
    assert (keys / "lab.key").read_text().startswith("pcc-hmac-sha256 ")
    assert (keys / "planner.key.pub").read_text().startswith("pcc-ed25519-public ")
    assert len(pcc_auth.read_key(keys / "lab.key")) == 32
    line = one_line_exit_2(BIN / "pcc-keygen", "hmac", keys / "lab.key")
    assert "cannot create (File exists)" in line
    rc, out, _ = run(BIN / "pcc-keygen", "--help")
    assert rc == 0 and "pcc-keygen hmac FILE" in out
    assert run(BIN / "pcc-keygen", "rsa", keys / "x")[0] == 2


def test_sign_needs_an_owner_only_secret_key_and_refuses_before_planning(tmp_path, keys):
    task = TASKS / "block_3r.yaml"
    loose = tmp_path / "loose.key"
    loose.write_text((keys / "planner.key").read_text())
    loose.chmod(0o640)
    rc, _, err = run_plan("instantaneous", task, "--out", tmp_path / "p.lcm", "--sign", loose)
    assert rc == 2 and err.strip() == (f"pcc-plan: --sign: key file {loose}: mode 0640 lets group or others read or "
                                       f"change it; chmod 600 {loose}"), err
    rc, _, err = run_plan("instantaneous", task, "--out", tmp_path / "p.lcm", "--sign", keys / "planner.key.pub")
    assert rc == 2 and "mode 0644 lets group or others read" in err, err  # a public key is no secret
    rc, _, err = run_plan("instantaneous", task, "--out", tmp_path / "p.lcm", "--sign", keys / "lab.key")
    assert rc == 2 and "expected one line 'pcc-ed25519-secret'" in err, err
    rc, _, err = run_plan("instantaneous", task, "--sign", keys / "planner.key")
    assert rc == 2 and "--sign goes with --out" in err, err
    assert not (tmp_path / "p.lcm").exists()


def test_signed_plan_plays_with_its_key_and_is_refused_otherwise(plans, keys):
    summary = json.loads((plans / "signed.lcm.json").read_text())
    pub = (keys / "planner.key.pub").read_text().split()[1]
    assert summary["plan"]["signer"] == pub
    assert json.loads((plans / "plain.lcm.json").read_text())["plan"]["signer"] is None
    trust = ["--trust-key", keys / "planner.key.pub"]
    rc, out, err = run(BIN / "pcc-rt", "--plan", plans / "signed.lcm", "--arm", ARM, "--check", *trust)
    assert rc == 0 and f"signed by {pub[:16]}" in out, (out, err)
    # without --trust-key both play
    for name in ("signed.lcm", "plain.lcm"):
        assert run(BIN / "pcc-rt", "--plan", plans / name, "--arm", ARM, "--check")[0] == 0
    line = one_line_exit_2(BIN / "pcc-rt", "--plan", plans / "plain.lcm", "--arm", ARM, "--check", *trust)
    assert line.endswith("plan: not signed (a trusted key is configured; sign with pcc-plan --sign)")
    line = one_line_exit_2(BIN / "pcc-rt", "--plan", plans / "signed.lcm", "--arm", ARM, "--check",
                           "--trust-key", keys / "other.key.pub")
    assert line.endswith("plan: signed by a key that is not trusted (--trust-key)")
    # one of several trusted keys
    rc, _, err = run(BIN / "pcc-rt", "--plan", plans / "signed.lcm", "--arm", ARM, "--check",
                     "--trust-key", keys / "other.key.pub", *trust)
    assert rc == 0, err


def rewrite(src, dst, change):
    """The plan log with change(events) applied and every knot's own CRC made right again (the
    header, and so its CRC over the knots, as signed)."""
    events = lcmlog.read_log(src)
    change(events)
    crc = 0
    for e in events:
        if e.channel == "PCC_PLAN_KNOT":
            k = PCC.plan_knot_t.decode(e.data)
            k.crc32 = 0
            body = k.encode()[:-4]
            c = zlib.crc32(body)
            k.crc32 = c - (1 << 32) if c >= 1 << 31 else c
            e.data = k.encode()
    lcmlog.write_log(dst, events)


def test_a_changed_signed_plan_is_refused_at_what_changed(plans, keys, tmp_path):
    trust = ["--trust-key", keys / "planner.key.pub"]

    def knot_value(events):
        k = PCC.plan_knot_t.decode(events[7].data)  # knot 5
        k.v = [k.v[0] + 1e-6] + list(k.v[1:])
        events[7].data = k.encode()

    def header_cost(events):
        h = PCC.plan_header_t.decode(events[0].data)
        h.cost = h.cost * 2
        events[0].data = h.encode()

    def dropped(events):
        del events[10]

    def unsigned_signature_removed(events):
        del events[1]

    # pcc-rt without --trust-key: the exit status of its own checks (CRC over the knots, gaps)
    plain_status = {"knot_value": 2, "header_cost": 0, "dropped": 2, "unsigned_signature_removed": 0}
    for change, expect in ((knot_value, "plan: knot 5 is not the signed one (changed, reordered or forged)"),
                           (header_cost, "plan: the signature does not verify (header or knots changed, or forged)"),
                           (dropped, "plan: knot 8 is not the signed one"),
                           (unsigned_signature_removed, "plan: not signed")):
        bad = tmp_path / f"{change.__name__}.lcm"
        rewrite(plans / "signed.lcm", bad, change)
        assert run(BIN / "pcc-rt", "--plan", bad, "--arm", ARM, "--check")[0] == plain_status[change.__name__]
        line = one_line_exit_2(BIN / "pcc-rt", "--plan", bad, "--arm", ARM, "--check", *trust)
        assert expect in line, line


def test_key_files_of_pcc_rt_and_pcc_sim_are_checked_first(plans, keys, tmp_path):
    loose = tmp_path / "loose.key"
    loose.write_text((keys / "lab.key").read_text())
    loose.chmod(0o644)
    base = [BIN / "pcc-rt", "--plan", plans / "plain.lcm", "--arm", ARM, "--lcm-url", "memq://"]
    assert "mode 0644 lets group or others read or change it; chmod 600" in one_line_exit_2(*base, "--auth-key", loose)
    assert "cannot open (No such file or directory)" in one_line_exit_2(*base, "--auth-key", tmp_path / "none")
    assert "expected one line 'pcc-hmac-sha256'" in one_line_exit_2(*base, "--auth-key", keys / "planner.key")
    assert "not with --loopback" in one_line_exit_2(BIN / "pcc-rt", "--plan", plans / "plain.lcm", "--arm", ARM,
                                                    "--loopback", "--auth-key", keys / "lab.key")
    assert "classic CAN frames have no room for a MAC" in one_line_exit_2(
        BIN / "pcc-rt", "--plan", plans / "plain.lcm", "--arm", ARM, "--can", "vcan0", "--auth-key", keys / "lab.key")
    writable_pub = tmp_path / "w.pub"
    writable_pub.write_text((keys / "planner.key.pub").read_text())
    writable_pub.chmod(0o666)
    assert "lets group or others change it; chmod 644" in one_line_exit_2(*base, "--trust-key", writable_pub)
    too_many = [a for _ in range(9) for a in ("--trust-key", keys / "planner.key.pub")]
    assert "--trust-key: at most 8 keys" in one_line_exit_2(*base, *too_many)
    rc, _, err = run(BIN / "pcc-sim", "--task", TASKS / "block_3r.yaml", "--lcm-url", "memq://", "--auth-key", loose)
    assert rc == 2 and "pcc-sim: --auth-key: key file" in err and "chmod 600" in err, err
    rc, _, err = run(BIN / "pcc-sim", "--task", TASKS / "block_3r.yaml", "--can", "vcan0", "--auth-key", keys / "lab.key")
    assert rc == 2 and "classic CAN frames have no room for a MAC" in err, err


def test_python_sealer_matches_the_c_side_and_lcmlog_checks_a_log(keys, tmp_path):
    """tools/pcc_auth.py: every refusal reason, and lcmlog decoding sealed messages and, with
    --auth-key, classifying them (that Python and C agree is checked in security.attacks_netns:
    the recording of pcc-rt's and pcc-sim's messages opens in Python, and pcc_offset.py's
    offsets are taken by pcc-rt)."""
    key = pcc_auth.read_key(keys / "lab.key")
    s = pcc_auth.Sealer(key, sender=7)
    o = pcc_auth.Opener(key)
    st = PCC.joint_state_t()
    st.n_q, st.seq = 6, 1
    msg = s.seal("PCC_JOINT_STATE", st.encode(), now=1_000_000)
    assert o.open("PCC_JOINT_STATE", msg, now=1_000_000) == st.encode()
    for bad, reason in ((msg[:-1] + bytes([msg[-1] ^ 1]), "replayed"), (msg, "replayed"), (msg[:-10], "truncated"),
                        (st.encode(), "unauthenticated")):
        with pytest.raises(pcc_auth.AuthError) as e:
            o.open("PCC_JOINT_STATE", bad, now=1_000_000)
        assert e.value.reason in (reason, "forged"), (e.value.reason, reason)
    with pytest.raises(pcc_auth.AuthError) as e:
        pcc_auth.Opener(key).open("PCC_TASK_OFFSET", msg, now=1_000_000)
    assert e.value.reason == "forged"
    with pytest.raises(pcc_auth.AuthError) as e:
        pcc_auth.Opener(key).open("PCC_JOINT_STATE", msg, now=4_000_000)
    assert e.value.reason == "stale"
    # lcmlog decodes sealed messages and, with the key, classifies them
    log = tmp_path / "sealed.lcm"
    import lcm
    w = lcm.EventLog(str(log), "w", overwrite=True)
    w.write_event(1_000_000, "PCC_JOINT_STATE", msg)
    w.write_event(1_000_100, "PCC_JOINT_STATE", msg)
    w.write_event(1_000_200, "PCC_JOINT_STATE", pcc_auth.Sealer(os.urandom(32)).seal("PCC_JOINT_STATE", st.encode(),
                                                                                      now=1_000_200))
    w.close()
    rc, out, err = run(sys.executable, ROOT / "tools" / "lcmlog.py", log, "--build", BUILD, "--summary",
                       "--auth-key", keys / "lab.key")
    assert rc == 0, err
    assert out.split("\n")[:3] == ["PCC_JOINT_STATE pcc.joint_state_t 1", "PCC_JOINT_STATE refused: forged 1",
                                   "PCC_JOINT_STATE refused: replayed 1"], out
    rc, out, err = run(sys.executable, ROOT / "tools" / "lcmlog.py", log, "--build", BUILD, "--summary")
    assert rc == 0 and out.strip() == "PCC_JOINT_STATE pcc.joint_state_t 3", (out, err)


def test_pcc_offset_refuses_bad_input(keys, tmp_path):
    tool = ROOT / "tools" / "pcc_offset.py"
    for args, frag in ((["--dx", "a,b"], "comma separated numbers"), (["--dx", "1,2,3,4"], "1 to 3 finite numbers"),
                       (["--dx", "0.001", "--rate", "0"], "--rate > 0"),
                       (["--dx", "0.001", "--auth-key", tmp_path / "none"], "--auth-key:")):
        rc, out, err = run(sys.executable, tool, *args)
        assert rc == 2 and frag in err and len(err.strip().splitlines()) == 1, (args, err)
