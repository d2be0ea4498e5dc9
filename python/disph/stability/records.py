"""What a run record says, in words: its settings string, the reason a run
failed, its variant and label, its rescues; number formatting for the prose."""
from __future__ import annotations

import math
import re


def settings_string(d):
    return ";".join("%s=%s" % (k, _fmt_setting(v)) for k, v in d.items())


def _fmt_setting(v):
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, float) and v.is_integer():
        return "%d" % v
    return "%s" % v


def short_reason(msg):
    """A few words for a failure message: the cause and the particle."""
    if not msg:
        return ""
    if msg.startswith("suite:"):
        return "suite budget exceeded (no library error)"
    part = re.search(r"particle (\d+)", msg) or re.search(r"h\[(\d+)\]", msg)
    pid = " particle %s" % part.group(1) if part else ""
    if "DT_STALL" in msg:
        crit = re.search(r"by the (.+?) criterion", msg)
        return "stall (DT_STALL)%s, %s" % (pid, crit.group(1) if crit else "")
    if "DT_MIN" in msg:
        return "DT_MIN%s" % pid
    if "needs 2h above half the periodic box" in msg:
        return "h: 2h > half the periodic box%s" % pid
    if "did not converge" in msg:
        return "h did not converge%s" % pid
    if "constraint weight too small" in msg:
        return "h: weight too small (u collapsed)%s" % pid
    nf = re.search(r"non-finite (\w+(?: \w+)?)", msg)
    if nf:
        return "non-finite %s%s" % (nf.group(1), pid)
    if "not positive" in msg:
        return "dt not positive%s" % pid
    return msg.split(": ", 1)[-1][:60]


def _variant(r, drop=()):
    """The settings of a record without gradh (the scheme label carries it)
    and without the keys in drop."""
    return ";".join(kv for kv in r["settings"].split(";") if kv and
                    kv.split("=")[0] not in ("gradh",) + tuple(drop))


def _base_records(records, case):
    return [r for r in records if r["case"] == case and not r.get("rescue_of")]


def _label(r):
    s = r["scheme"]
    extra = [kv for kv in r["settings"].split(";") if kv and not kv.startswith("gradh=")]
    return s + (" " + ",".join(extra) if extra else "")


def _rescued(records, r):
    """What rescued a failed base run (the 'rescue_what' of its first
    completed rescue), or ''."""
    for x in _rescues_of(records, r):
        if x["completed"]:
            return x.get("rescue_what", "")
    return ""


def _rescues_of(records, r):
    return [x for x in records if x.get("rescue_id") is not None and x.get("rescue_id") == r.get("rid")
            and x.get("rescue_of")]


def _g(x, d=3):
    try:
        f = float(x)
    except (TypeError, ValueError):
        return str(x)
    if not math.isfinite(f):
        return "-"
    return "%.*g" % (d, f)


def _md_escape(s):
    return s.replace("|", "\\|").replace("\n", " ")
