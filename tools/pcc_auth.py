#!/usr/bin/env python3
"""Authenticated pcc messages in Python (docs/security.md), the same wire format as
firmware/auth/pcc_msg_auth.h, with the standard library's hmac and hashlib:

    payload | b"PCA1" | sender (u32 BE) | seq (u64 BE) | tag (32 bytes)
    tag = HMAC-SHA256(key, b"pcc-msg-auth-1\\0" + channel + b"\\0" + payload + trailer[:16])

seq is the sender's clock in microseconds since the epoch, kept strictly increasing; a receiver
takes a message whose tag verifies, whose seq lies within the window around its own clock and
is above the last one taken from that sender.

    key = read_key("lab.key")                 # "pcc-hmac-sha256 HEX", mode 0600
    msg = Sealer(key).seal("PCC_TASK_OFFSET", payload)
    payload = Opener(key).open("PCC_TASK_OFFSET", msg)   # AuthError(reason) when refused
"""
import hashlib
import hmac
import os
import secrets
import stat
import struct
import time

MAGIC = b"PCA1"
TRAILER = 4 + 4 + 8 + 32
DOMAIN = b"pcc-msg-auth-1\0"
WINDOW_US = 2_000_000
MAX_SENDERS = 16
KINDS = ("pcc-hmac-sha256", "pcc-ed25519-secret", "pcc-ed25519-public")


class AuthError(Exception):
    """A refused message or key file; .reason is pcc_msg_auth_strerror's word (messages)."""

    def __init__(self, reason, line=None):
        super().__init__(line or reason)
        self.reason = reason


def read_key(path, kind="pcc-hmac-sha256"):
    """The 32-byte key of a key file, with the C reader's checks (pcc_key_file.h)."""
    st = os.lstat(path)
    if not stat.S_ISREG(st.st_mode):
        raise AuthError("permissions", f"key file {path}: not a regular file")
    open_bits = 0o022 if kind == "pcc-ed25519-public" else 0o077
    if st.st_mode & open_bits:
        raise AuthError("permissions", f"key file {path}: mode {st.st_mode & 0o7777:04o} lets group or others "
                                       f"{'change' if kind == 'pcc-ed25519-public' else 'read or change'} it")
    lines = [ln.strip() for ln in open(path, encoding="ascii", errors="replace").read().splitlines()]
    lines = [ln for ln in lines if ln and not ln.startswith("#")]
    words = lines[0].split() if len(lines) == 1 else []
    if len(words) != 2 or words[0] != kind or len(words[1]) != 64:
        raise AuthError("format", f"key file {path}: expected one line '{kind}' and 64 hex digits")
    try:
        return bytes.fromhex(words[1])
    except ValueError:
        raise AuthError("format", f"key file {path}: expected one line '{kind}' and 64 hex digits") from None


def write_key(path, key, kind="pcc-hmac-sha256"):
    """A new key file (never overwritten): 0600, or 0644 for a public key."""
    mode = 0o644 if kind == "pcc-ed25519-public" else 0o600
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, mode)
    with os.fdopen(fd, "w") as f:
        os.fchmod(f.fileno(), mode)
        f.write(f"{kind} {key.hex()}\n")


def now_us():
    return time.time_ns() // 1000


def tag(key, channel, payload, head16):
    return hmac.new(key, DOMAIN + channel.encode() + b"\0" + payload + head16, hashlib.sha256).digest()


def split(data):
    """(payload, (sender, seq)) of a sealed message, or (data, None) without a trailer."""
    if len(data) >= TRAILER and data[-TRAILER:-TRAILER + 4] == MAGIC:
        sender, seq = struct.unpack(">IQ", data[-TRAILER + 4:-32])
        return data[:-TRAILER], (sender, seq)
    return data, None


class Sealer:
    """Seals messages of one sender."""

    def __init__(self, key, sender=None):
        self.key = key
        self.sender = sender if sender else secrets.randbelow(0xFFFFFFFF) + 1
        self.seq = 0

    def seal(self, channel, payload, now=None):
        now = now_us() if now is None else now
        self.seq = now if now > self.seq else self.seq + 1
        head = MAGIC + struct.pack(">IQ", self.sender, self.seq)
        return payload + head + tag(self.key, channel, payload, head)


class Opener:
    """Checks received messages like pcc_msg_auth_open; counts by reason in .refused."""

    def __init__(self, key, window_us=WINDOW_US):
        self.key, self.window = key, window_us
        self.latest = 0  # the latest clock seen: older than the window from it is stale
        self.peers = {}
        self.taken = 0
        self.refused = {}

    def _refuse(self, reason):
        self.refused[reason] = self.refused.get(reason, 0) + 1
        raise AuthError(reason)

    def open(self, channel, data, now=None):
        now = now_us() if now is None else now
        if len(data) < TRAILER or data[-TRAILER:-TRAILER + 4] != MAGIC:
            self._refuse("truncated" if MAGIC in data else "unauthenticated")
        payload, head, got = data[:-TRAILER], data[-TRAILER:-32], data[-32:]
        if not hmac.compare_digest(tag(self.key, channel, payload, head), got):
            self._refuse("forged")
        sender, seq = struct.unpack(">IQ", head[4:])
        self.latest = max(self.latest, now)
        if seq > now + self.window or seq + self.window < self.latest:
            self._refuse("stale")
        if sender in self.peers and seq <= self.peers[sender]:
            self._refuse("replayed")
        if sender not in self.peers:
            self.peers = {s: q for s, q in self.peers.items() if q + self.window >= self.latest}
            if len(self.peers) == MAX_SENDERS:
                self._refuse("too many senders")
        self.peers[sender] = seq
        self.taken += 1
        return payload
