#!/usr/bin/env python3
"""Host side of the can_faults job (docs/reliability.md), run after the guest reported back:
reads the candump -L log of the bus (error frames included), can_inject's JSON line and the end
lines of pcc-rt and pcc-sim, checks every fault and writes the report as JSON.

Ticks are SYNC frames counted from the runtime's first heartbeat reporting RUN, as can_inject
counts them; the runtime's supervisor state is that of its heartbeats (0x77F, sent in the tick
the state changes, after the tick's command). Checks:
  counted   the runtime's counters equal what was injected: err_frames every error frame,
            err_passive, bus_off, restarted (active and restart), repeated, bad_crc, reordered
            (or mixed), and for the silence one heartbeat timeout and at least one sequence
            restart per drive; lost counters and timeouts as the log's sequences show them; the
            log holds every injected frame and no other damaged one
  HOLD      error passive, bus-off and every damaged state frame: HOLD (reason bad frame) 0..2
            ticks after the injected frame is in the log (a late can_inject's own count of
            ticks lags the bus, and is reported as injector_tick); warnings and protocol
            errors: none; the silence: HOLD (reason stale) at most stale_ticks + 1 = 21 ticks
            after the plant's last state, or HOLD kept if a fault before it still holds;
            back in RUN after error active, a restart, a damaged frame or the states' return:
            never before 100 ticks, and at the latest 2 ticks after the log shows that the
            runtime must have counted 100 ticks with a recent state (see due(); a stall of the
            emulated guest restarts the runtime's count)
  commands  a SYNC and its VSA block every tick with consecutive counters (no tick without a
            command, HOLD included); every value inside the arm's actuator ranges; no change
            above the rate limit per tick plus one LSB of the field
  end       pcc-rt ends in RUN with exit 0 at the plan's last sample, never in FAULT
usage: can_faults.check.py OUT_DIR REPORT_JSON (exit 0 when every check passed)"""
import json
import os
import re
import sys

out, report = sys.argv[1], sys.argv[2]
job_dir = os.path.dirname(os.path.abspath(out))
job_in = os.path.join(job_dir, "in")
repo = os.path.abspath(os.path.join(os.path.dirname(__file__), os.pardir, os.pardir, os.pardir))
sys.path.insert(0, os.path.join(repo, "tools"))
import arm_file  # noqa: E402
import lcmlog  # noqa: E402
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from end_lines import counters, crc8, num  # noqa: E402

LINE = re.compile(r"\((\d+\.\d+)\) (\S+) ([0-9A-Fa-f]+)#([0-9A-Fa-f]*)$")
CAN_ERR_FLAG = 0x20000000
LSB_P, LSB_C = 2.0 ** -13, 2.0 ** -15  # classic phi_p, phi_c
PCC = lcmlog.load_types(os.environ.get("BUILD"))  # vcan.py runs this with the job's BUILD
STATUS_T = PCC.rt_status_t
INIT, RUN, HOLD, FAULT = STATUS_T.STATE_INIT, STATUS_T.STATE_RUN, STATUS_T.STATE_HOLD, STATUS_T.STATE_FAULT
REASON_STALE, REASON_BAD_FRAME = 1, 2
STALE_TICKS, RESUME_TICKS, RESUME_SLACK = 20, 100, 2
SEQ_RESTART_TICKS, HB_TIMEOUT_TICKS = 8, 250  # pcc_can_rx: counter modulus / 2; pcc_transport_can
HOLDING = ("passive", "busoff", "dup", "old", "corrupt")
RESUMING = ("active", "restarted")
ERROR_FRAMES = ("warn", "prot", "passive", "active", "busoff", "restarted")


def text(name, base=out):
    p = os.path.join(base, name)
    return open(p).read() if os.path.isfile(p) else ""


problems = []


def need(ok, what):
    if not ok:
        problems.append(what)


doc = arm_file.load(os.path.join(job_in, "arm.yaml"))
arm = dict(doc["arm"], actuator=arm_file.runtime(doc)["actuator"])  # links, vsa, actuator
n = len(arm["links"])
step = arm["actuator"]["rate"] / 1000.0  # rad per tick at the plan's 1 kHz
plan_header, _ = lcmlog.read_plan(os.path.join(job_in, "plan.lcm"), PCC)
plan_last = round(plan_header.duration_s * 1e6 / plan_header.dt_us)  # the plan's last tick
rt_txt, sim_txt = text("rt.txt"), text("sim.txt")
rt_end, rt_can = counters(rt_txt, "pcc-rt: ticks "), counters(rt_txt, "pcc-rt: can ")
sim_can = counters(sim_txt, "pcc-sim: can ")
try:
    inj = json.loads(text("inject.json").strip().splitlines()[-1])
except (IndexError, ValueError):
    inj = {"done": [], "missed": -1, "counts": {}}
done = [(int(t), a) for t, a in inj["done"]]
cnt = {a: sum(1 for _, b in done if b == a) for a in ("warn", "prot", "passive", "active", "busoff",
                                                      "restarted", "dup", "old", "corrupt")}

import cantools  # noqa: E402
db = cantools.database.load_file(os.path.join(repo, "can", "pcc.dbc"))

tick = -1
syncs = {}  # tick -> (counter, [phi_p])
vsa = {}  # tick -> (counter, [phi_c])
hb = []  # (tick, state, reason) of the runtime's heartbeats from RUN on
state_ticks = []  # ticks with a STATE_J1 from the plant
whole_ticks = set()  # ticks with the state's last frame (STATE_Jn: the state is whole)
seqs = {}  # frame id -> [(tick, counter)] of the drives' states and heartbeats
on_bus = {"error": [], "corrupt": [], "dup": [], "old": []}  # ticks the injected frames are logged in
j1_last, j1_tick = None, None  # the counter and tick of the last STATE_J1 a receiver would take
decode_errors = 0
for line in text("faults.log").splitlines():
    m = LINE.match(line.strip())
    if not m:
        continue
    fid, d = int(m[3], 16), bytes.fromhex(m[4])
    if fid & CAN_ERR_FLAG:
        if tick >= 0:
            on_bus["error"].append(tick)
        continue
    if tick < 0:
        if fid == 0x77F and len(d) >= 4 and (d[1] >> 4) == RUN:
            tick = 0
            hb.append((0, RUN, d[3]))
        continue
    if crc8(bytes([fid & 0xFF, fid >> 8, len(d)]) + d[1:]) != d[0]:
        on_bus["corrupt"].append(tick)
        continue
    try:
        v = db.decode_message(fid, d)
    except Exception:  # noqa: BLE001 (cantools raises several kinds)
        decode_errors += 1
        continue
    if fid == 0x080:
        tick += 1
        syncs[tick] = (d[1] & 0x0F, [v["phi_p%d" % (j + 1)] for j in range(n)])
    elif fid == 0x201:
        vsa[tick] = (d[1] & 0x0F, [v["phi_c%d" % (j + 1)] for j in range(n)])
    elif fid == 0x181:
        dj = (d[1] - j1_last) % 16 if j1_last is not None else 1
        if (dj == 0 or dj > 8) and tick - j1_tick < SEQ_RESTART_TICKS:
            on_bus["dup" if dj == 0 else "old"].append(tick)  # a copy of the latest, or an older one
            continue
        j1_last, j1_tick = d[1] & 0x0F, tick
        state_ticks.append(tick)
    elif fid == 0x77F:
        hb.append((tick, d[1] >> 4, d[3]))
    if fid == 0x180 + n:
        whole_ticks.add(tick)
    if 0x181 <= fid <= 0x180 + n or 0x701 <= fid <= 0x700 + n:
        seqs.setdefault(fid, []).append((tick, d[1] & 0x0F))


def expected_sequences():
    """What the runtime's sequence checks (pcc_can_seq_check, 4-bit counters) must count for the
    frames in the log: lost counters and heartbeat timeouts, each as a range [low, high]. A state
    frame's sequence restarts after 8 ticks without one (a counter may have wrapped), a
    heartbeat's after its timeout of 250 ms (250 ticks). The runtime's ticks and the log's differ
    by up to 2 (see due()), so a gap within 2 ticks of a limit may or may not restart it."""
    lost, timeouts = [0, 0], [0, 0]
    for fid, seq in seqs.items():
        limit = HB_TIMEOUT_TICKS if fid >= 0x701 else SEQ_RESTART_TICKS
        last_t, last_c = None, None
        for t, c in seq:
            restart = 0 if last_t is None or t - last_t <= limit - 2 else (2 if t - last_t >= limit + 2 else 1)
            d = (c - last_c) % 16 if last_c is not None else 1
            if restart == 0 and (d == 0 or d > 8):
                continue  # refused: a repeated or older frame (injected)
            # restart 2: surely restarted; 1: either way
            lost[0] += 0 if restart else d - 1
            lost[1] += 0 if restart == 2 else d - 1
            if fid >= 0x701:
                timeouts[0] += restart == 2
                timeouts[1] += restart >= 1
            last_t, last_c = t, c
    return lost, timeouts


# each action at the tick its frame is in the log (the injector's count of ticks may lag the
# bus when it is late): error frames in the order written, one state frame of each kind
written = sorted(range(len(done)), key=lambda i: done[i][0])
queues = {k: list(v) for k, v in on_bus.items()}
at_bus = []
for i in written:
    t, a = done[i]
    q = queues["error" if a in ERROR_FRAMES else a]
    at_bus.append((q.pop(0) if q else None, a, t))
on_bus_missing = [a for t, a, _ in at_bus if t is None]
done = [(t, a) for t, a, _ in at_bus if t is not None]
injector_ticks = {(t, a): ti for t, a, ti in at_bus}

err_frames_logged, bad_crc_logged = len(on_bus["error"]), len(on_bus["corrupt"])

# supervisor transitions
entries, resumes, prev = [], [], RUN
for t, s, why in hb:
    if s != prev:
        if s == HOLD:
            entries.append((t, why))
        elif s == RUN:
            resumes.append(t)
    prev = s
max_state = max((s for _, s, _ in hb), default=INIT)

env = dict(l.split("=", 1) for l in text("job.env").split() if "=" in l)
r = {"time_scale": float(text("time_scale", job_in).strip() or 1), "run_s": float(env.get("run_s", 0) or 0),
     "injected": dict(cnt), "inject_missed": inj.get("missed"),
     "ticks_from_run": tick, "rt_ticks": num(rt_end, "ticks"), "final_state": rt_end.get("state", "?"),
     "plan_index": num(rt_end, "plan_index"), "plan_last": plan_last,
     "max_state": lcmlog.state_names(STATUS_T).get(max_state, "?"),
     "hold_entries": [[t, {1: "stale", 2: "bad_frame"}.get(w, w)] for t, w in entries], "run_again": resumes,
     "error_frames_in_log": err_frames_logged, "bad_crc_in_log": bad_crc_logged, "decode_errors": decode_errors,
     "rt_counters": {k: num(rt_can, k) for k in ("err_frames", "err_passive", "bus_off", "restarted", "bad_crc",
                                                 "repeated", "reordered", "mixed", "lost", "bad_dlc", "resync",
                                                 "hb_timeout", "hold", "hold_polls", "tx_drop")},
     "rt_deadline_misses": num(rt_end, "deadline_misses"), "faults": []}

# counted
k = r["rt_counters"]
n_err = sum(cnt[a] for a in ERROR_FRAMES)
need(inj.get("missed") == 0, "can_inject did not do every action: %s" % inj)
need(not on_bus_missing and not any(queues.values()),
     "injected frames not in the log: %s; in the log but not injected: %s" % (on_bus_missing, queues))
need(k["err_frames"] == n_err, "err_frames %d, injected %d" % (k["err_frames"], n_err))
need(err_frames_logged == n_err, "%d error frames in the log, injected %d" % (err_frames_logged, n_err))
need(k["err_passive"] == cnt["passive"], "err_passive %d of %d" % (k["err_passive"], cnt["passive"]))
need(k["bus_off"] == cnt["busoff"], "bus_off %d of %d" % (k["bus_off"], cnt["busoff"]))
need(k["restarted"] == cnt["active"] + cnt["restarted"], "restarted %d" % k["restarted"])
need(k["repeated"] == cnt["dup"], "repeated %d of %d" % (k["repeated"], cnt["dup"]))
need(k["bad_crc"] == cnt["corrupt"] == bad_crc_logged, "bad_crc %d (log %d) of %d" % (k["bad_crc"], bad_crc_logged, cnt["corrupt"]))
need(k["reordered"] + k["mixed"] == cnt["old"], "reordered + mixed %d of %d" % (k["reordered"] + k["mixed"], cnt["old"]))
# the silence (300 of the runtime's ticks) times out each drive's heartbeat and restarts the
# state sequences (at least once per part: a stall of the guest longer than 8 ticks restarts
# them once more); lost counters and timeouts as the log shows them
lost_log, timeouts_log = expected_sequences()
r["expected_from_log"] = {"lost": lost_log, "hb_timeout": timeouts_log}
need(lost_log[0] <= k["lost"] <= lost_log[1] and timeouts_log[0] <= k["hb_timeout"] <= timeouts_log[1],
     "lost %d, hb_timeout %d; the log shows %s and %s" % (k["lost"], k["hb_timeout"], lost_log, timeouts_log))
need(timeouts_log[0] == n, "the silence surely timed out %d of %d heartbeats" % (timeouts_log[0], n))
need(k["resync"] >= n, "silence: resync %d (at least %d)" % (k["resync"], n))
need(k["bad_dlc"] == 0 and decode_errors == 0, "bad_dlc %d, undecodable %d" % (k["bad_dlc"], decode_errors))

# HOLD latencies


def state_at(t):
    """The runtime's state by its heartbeats before tick t (a HOLD entry at t is not yet)."""
    s = RUN
    for h, st, _ in hb:
        if h >= t:
            break
        s = st
    return s


# the silence: the longest gap between the plant's states
gaps = [(b - a, a, b) for a, b in zip(state_ticks, state_ticks[1:])]
g = max(gaps, default=(0, 0, 0))
# what restarts the runtime's count of clean ticks: a fault, its clearing, the states' return
restarts = sorted([t for t, a in done if a in HOLDING + RESUMING] + [g[2]])


def due(start):
    """The tick by which the runtime has surely counted 100 clean ticks after start; None if the
    log has none. A frame logged in tick t (after SYNC t) is read by the runtime's poll in tick
    t + 1 or, if it came during that tick's compute, t + 2; so tick u surely sees a state at most
    2 ticks old (the supervisor's resume rule, PCC_SUP_RESUME_MAX_AGE) when the log has a whole
    state in tick u - 2 or u - 3, and the fault logged in tick start is read by start + 2."""
    run = 0
    for u in range(start + 3, tick + 1):
        run = run + 1 if (u - 2 in whole_ticks or u - 3 in whole_ticks) else 0
        if run >= RESUME_TICKS:
            return u
    return None


def resumed(f, start, what):
    """Checks the first RUN after start: not before 100 ticks, and not more than 2 ticks after
    due() from the last restart of the count before it."""
    back = [x for x in resumes if x > start]
    f["run_after_ticks"] = back[0] - start if back else None
    last = max([x for x in restarts if start <= x < back[0]] if back else [start])
    d = due(last)
    f["run_due_after_ticks"] = d - start if d is not None else None
    need(bool(back) and d is not None and RESUME_TICKS <= back[0] - start <= d - start + RESUME_SLACK,
         "%s: RUN again after %s ticks, expected 100 to %s (the log's states)"
         % (what, f["run_after_ticks"], None if d is None else d - start + RESUME_SLACK))


in_hold = 0
for t, a in done:
    f = {"tick": t, "injector_tick": injector_ticks[(t, a)], "action": a, "state_before": state_at(t)}
    if a in HOLDING and f["state_before"] != RUN:
        # a stall of the guest stretched the previous HOLD: this fault must keep it 100 ticks more
        in_hold += 1
        resumed(f, t, "%s at tick %d in HOLD" % (a, t))
    elif a in HOLDING:
        hit = [(h, w) for h, w in entries if t <= h <= t + 2]
        f["hold_after_ticks"] = hit[0][0] - t if hit else None
        need(bool(hit) and hit[0][1] == REASON_BAD_FRAME, "%s at tick %d: no HOLD (bad frame) within 2 ticks" % (a, t))
        resumed(f, t, "%s at tick %d" % (a, t))  # passive and bus-off: after their clearing
    elif a in RESUMING:
        resumed(f, t, "%s at tick %d" % (a, t))
    else:
        f["hold_within_21"] = any(t <= h <= t + STALE_TICKS + 1 for h, _ in entries)
        need(not f["hold_within_21"], "%s at tick %d held the runtime" % (a, t))
    r["faults"].append(f)
sil = {"action": "silence", "last_state_tick": g[1], "states_back_tick": g[2], "ticks": g[0] - 1}
stale = [h for h, w in entries if w == REASON_STALE and g[1] < h <= g[2]]
sil["hold_after_ticks"] = stale[0] - g[1] if stale else None
# the silence begins by the plant's clock, the faults by the runtime's ticks: a stall of the
# guest can move it into the HOLD of an earlier fault, which it must then keep
sil["state_before"] = state_at(g[1] + STALE_TICKS)
need(g[0] > STALE_TICKS + 1, "no silence of the plant longer than %d ticks in the log" % (STALE_TICKS + 1))
if sil["state_before"] == HOLD:
    in_hold += 1
else:
    need(bool(stale) and STALE_TICKS <= stale[0] - g[1] <= STALE_TICKS + 1,
         "silence: HOLD (stale) %s ticks after the last state, expected 20..21" % sil["hold_after_ticks"])
resumed(sil, g[2], "silence, states back at tick %d" % g[2])
r["faults"].append(sil)
expected_holds = sum(cnt[a] for a in HOLDING) + 1 - in_hold
r["faults_in_hold"] = in_hold
need(len(entries) == expected_holds, "%d HOLD entries, expected %d" % (len(entries), expected_holds))
need(max_state < FAULT, "the runtime went to FAULT")

# commands
lo = [arm["actuator"]["primary"][0]] * n + [arm["vsa"]["phi"][0]] * n
hi = [arm["actuator"]["primary"][1]] * n + [arm["vsa"]["phi"][1]] * n
lsb = [LSB_P] * n + [LSB_C] * n
missing, order, out_of_range, over_rate, worst = 0, 0, 0, 0, 0.0
prev = None
for t in range(1, tick + 1):
    if t not in syncs or t not in vsa or vsa[t][0] != syncs[t][0]:
        missing += 1
        prev = None
        continue
    if prev is not None and syncs[t][0] != (syncs[t - 1][0] + 1) % 16:
        order += 1
    phi = syncs[t][1] + vsa[t][1]
    out_of_range += any(v < a - 1e-12 or v > b + 1e-12 for v, a, b in zip(phi, lo, hi))
    if prev is not None:
        for v, w, q in zip(phi, prev, lsb):
            worst = max(worst, abs(v - w) / step)
            over_rate += abs(v - w) > step + q + 1e-12
    prev = phi
r["commands"] = {"ticks": tick, "missing": missing, "counter_out_of_order": order, "out_of_range": out_of_range,
                 "over_rate": over_rate, "max_change_over_rate_limit": round(worst, 4)}
need(tick > 1000, "%d ticks recorded" % tick)
need(missing == 0 and order == 0, "ticks without a whole command %d, counters out of order %d" % (missing, order))
need(out_of_range == 0 and over_rate == 0, "commands out of range %d, over the rate limit %d" % (out_of_range, over_rate))

# end
need(r["final_state"] == "RUN" and "rc=0" in rt_txt and r["plan_index"] == r["plan_last"],
     "pcc-rt ended %s at plan index %d of %d (%s)" % (r["final_state"], r["plan_index"], r["plan_last"],
                                                     (rt_txt.strip().splitlines() or ["no output"])[-1]))
need(num(sim_can, "tx_err") == 0 and num(sim_can, "rx_err") == 0, "pcc-sim write or read errors")

r["problems"] = problems
with open(report, "w") as fh:
    json.dump(r, fh, indent=2)
for p in problems:
    print("can_faults: " + p, file=sys.stderr)
lat = [f.get("hold_after_ticks") for f in r["faults"] if f.get("hold_after_ticks") is not None]
print("can_faults: %d faults injected (%d error frames), %d HOLD entries (latency %s ticks), counters %s; "
      "%d ticks, commands out of range %d, over rate %d; end %s" %
      (len(done) + 1, n_err, len(entries), lat, "ok" if not problems else "see above", tick, out_of_range,
       over_rate, r["final_state"]), file=sys.stderr)
sys.exit(1 if problems else 0)
