"""The end lines of pcc-rt and pcc-sim as "key value" pairs (tests/security_netns.sh)."""


def end(path, prefix):
    """The pairs after prefix (e.g. "pcc-rt: auth") in the first line of path starting with it."""
    for line in open(path):
        if line.startswith(prefix):
            w = line.split()
            return {w[i]: w[i + 1] for i in range(len(prefix.split()), len(w) - 1)}
    raise SystemExit(f"FAIL: no '{prefix}' line in {path}")
