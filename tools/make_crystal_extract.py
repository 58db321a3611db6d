#!/usr/bin/python3
"""Write data/crystals_2015.json.gz: the columns granvox reads of the de Jong et al. 2015 DFT
elastic-tensor database (matminer's elastic_tensor_2015 file), in the source's pandas "split" JSON
layout, gzip, deterministic.

Usage (from the repository root):
    /usr/bin/python3 tools/make_crystal_extract.py --source FULL.json.gz [--output PATH]
                                                   [--per-system N] [--check]

FULL.json.gz is the full database as distributed for matminer (sha256 below; data/README.md says
where it comes from). --per-system N keeps only the first N records of each crystal system (default:
all). --check writes nothing: it rebuilds the extract in memory and exits 1 unless the source has the
expected checksum and the rebuilt bytes equal those at --output. Only the standard library is used;
the output bytes depend only on the source and the arguments (gzip mtime 0, no file name in the gzip
header, fixed key order and separators).
"""

import argparse
import gzip
import hashlib
import json
import os
import sys

import data_file

KEPT_COLUMNS = [
    "material_id",
    "formula",
    "space_group",
    "elastic_tensor",
    "compliance_tensor",
    "elastic_anisotropy",
    "K_Voigt",
    "K_Reuss",
    "G_Voigt",
    "G_Reuss",
]

# Upper space-group number of each crystal system, in increasing order.
SYSTEMS = [
    (2, "triclinic"),
    (15, "monoclinic"),
    (74, "orthorhombic"),
    (142, "tetragonal"),
    (167, "trigonal"),
    (194, "hexagonal"),
    (230, "cubic"),
]


def crystal_system(space_group):
    """The crystal system of an international space-group number (1..230)."""
    if not 1 <= space_group <= 230:
        raise ValueError(f"space group {space_group} outside 1..230")
    for upper, name in SYSTEMS:
        if space_group <= upper:
            return name
    raise AssertionError("unreachable")


# sha256 of matminer's elastic_tensor_2015.json.gz (1,116,915 bytes).
SOURCE_SHA256 = "8c3b342f75da7e7baa1b769b59554485fd647f4cb1da9318d0d1ba3b3b838183"


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--source", required=True, help="the full database (gzip JSON)")
    parser.add_argument("--output", default=os.path.join("data", "crystals_2015.json.gz"))
    parser.add_argument("--per-system", type=int, default=None,
                        help="records kept per crystal system (default: all)")
    parser.add_argument("--check", action="store_true",
                        help="compare with --output instead of writing it")
    args = parser.parse_args(argv)

    with open(args.source, "rb") as f:
        raw = f.read()
    digest = hashlib.sha256(raw).hexdigest()
    if digest != SOURCE_SHA256:
        print(f"{args.source}: sha256 {digest}, expected {SOURCE_SHA256}", file=sys.stderr)
        if args.check:
            sys.exit(1)
    table = json.loads(gzip.decompress(raw).decode("utf-8"))
    columns = table["columns"]
    position = {name: i for i, name in enumerate(columns)}
    missing = [c for c in KEPT_COLUMNS if c not in position]
    if missing:
        sys.exit(f"{args.source}: missing columns {missing}")

    taken = {name: 0 for _, name in SYSTEMS}
    index, data = [], []
    for row_index, row in zip(table["index"], table["data"]):
        system = crystal_system(row[position["space_group"]])
        if args.per_system is None or taken[system] < args.per_system:
            taken[system] += 1
            index.append(row_index)
            data.append([row[position[c]] for c in KEPT_COLUMNS])

    packed = data_file.pack({"columns": KEPT_COLUMNS, "index": index, "data": data})
    counts = ", ".join(f"{taken[name]} {name}" for _, name in SYSTEMS)
    summary = (f"{len(data)} records ({counts}), {len(packed)} bytes, "
               f"sha256 {hashlib.sha256(packed).hexdigest()}")
    data_file.write_or_check(args.output, packed, args.check, f"the extract of {args.source}",
                             summary)

if __name__ == "__main__":
    main(sys.argv[1:])
