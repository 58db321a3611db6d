"""What the data/ makers share: a JSON document packed deterministically (gzip mtime 0, no file
name, fixed separators) and either written or, with --check, compared byte for byte with the
file already there (tools/make_crystal_extract.py, tools/make_crystal_networks.py)."""

import gzip
import io
import json
import sys


def pack(doc):
    """The gzip bytes of doc as compact JSON; the same bytes for the same document."""
    text = json.dumps(doc, separators=(",", ":"))
    buffer = io.BytesIO()
    with gzip.GzipFile(filename="", mode="wb", fileobj=buffer, mtime=0, compresslevel=9) as gz:
        gz.write(text.encode("utf-8"))
    return buffer.getvalue()


def write_or_check(output, packed, check, what, summary):
    """Writes packed to output, or (check) exits 1 unless output holds exactly these bytes;
    `what` names where the bytes come from ("the extract of SOURCE"), summary describes them."""
    if check:
        with open(output, "rb") as f:
            if f.read() != packed:
                sys.exit(f"{output}: differs from {what} ({summary})")
        print(f"{output}: equal to {what}: {summary}")
        return
    with open(output, "wb") as out:
        out.write(packed)
    print(f"{output}: {summary}")
